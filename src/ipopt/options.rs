//! Ipopt options as the caller gives them, and their check against Ipopt's own registry of
//! options (read through the C++ shim, so that nothing is printed): an unknown name, a value of
//! the wrong kind or out of range is an [`IpoptError::InvalidOption`] before the solve starts.
//!
//! A value may be given in another form than the option's kind when the conversion is exact:
//! an integer for a number option, an integral number for an integer option, or a string that
//! parses as the option's number or integer (as in an Ipopt options file).

use std::ffi::{c_char, CStr, CString};
use std::fmt;

use super::sys;
use super::IpoptError;

/// An option value as the caller gave it.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum OptionValue {
    Str(String),
    Num(f64),
    Int(i64),
}

impl fmt::Display for OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptionValue::Str(s) => write!(f, "{s:?}"),
            OptionValue::Num(x) => write!(f, "{x}"),
            OptionValue::Int(i) => write!(f, "{i}"),
        }
    }
}

/// An option value in the form Ipopt takes it, after the check.
#[derive(Debug)]
pub(super) enum CheckedValue {
    Str(CString),
    Num(f64),
    Int(i32),
}

/// An option that passed the check, ready for `AddIpopt*Option`.
#[derive(Debug)]
pub(super) struct CheckedOption {
    pub(super) name: CString,
    pub(super) value: CheckedValue,
}

/// A proof that the caller holds the process-wide Ipopt lock (the shim's registry is not
/// thread-safe).
pub(super) type LockToken<'a> = std::sync::MutexGuard<'a, ()>;

/// Checks `name = value` against Ipopt's registry.
pub(super) fn check(name: &str, value: &OptionValue, _lock: &LockToken<'_>) -> Result<CheckedOption, IpoptError> {
    let invalid =
        |reason: String| IpoptError::InvalidOption { name: name.to_owned(), value: value.to_string(), reason };
    let c_name = CString::new(name).map_err(|_| invalid("the name contains a NUL byte".into()))?;
    let mut info = sys::gaitopt_option_info {
        kind: 0,
        has_lower: 0,
        lower_strict: 0,
        lower: 0.0,
        has_upper: 0,
        upper_strict: 0,
        upper: 0.0,
        unsupported: 0,
    };
    // SAFETY: c_name is a valid NUL-terminated string and info a valid out-pointer; the shim
    // catches every C++ exception; the caller holds the Ipopt lock.
    if unsafe { sys::gaitopt_option_info(c_name.as_ptr(), &mut info) } != 1 {
        return Err(invalid("Ipopt's option registry could not be read".into()));
    }
    if info.unsupported != 0 {
        return Err(invalid("Ipopt 3.11 marks this option unsupported (it can crash the solver)".into()));
    }
    let range = Range::from(&info);
    let checked = match info.kind as u32 {
        sys::gaitopt_option_kind_GAITOPT_OPTION_NUMBER => {
            let x = match value {
                OptionValue::Num(x) => *x,
                OptionValue::Int(i) => {
                    exact_f64(*i).ok_or_else(|| invalid("not exactly representable as a number".into()))?
                }
                OptionValue::Str(s) => {
                    s.trim().parse::<f64>().map_err(|_| invalid("this option takes a number".into()))?
                }
            };
            if x.is_nan() {
                return Err(invalid("NaN is not a valid number".into()));
            }
            range.check(x).map_err(invalid)?;
            CheckedValue::Num(x)
        }
        sys::gaitopt_option_kind_GAITOPT_OPTION_INTEGER => {
            let i = match value {
                OptionValue::Int(i) => *i,
                OptionValue::Num(x) => exact_i64(*x).ok_or_else(|| invalid("this option takes an integer".into()))?,
                OptionValue::Str(s) => {
                    s.trim().parse::<i64>().map_err(|_| invalid("this option takes an integer".into()))?
                }
            };
            let i = i32::try_from(i).map_err(|_| invalid("outside Ipopt's 32-bit integers".into()))?;
            range.check(f64::from(i)).map_err(invalid)?;
            CheckedValue::Int(i)
        }
        sys::gaitopt_option_kind_GAITOPT_OPTION_STRING => {
            let OptionValue::Str(s) = value else {
                return Err(invalid(format!("this option takes one of: {}", valid_strings(&c_name))));
            };
            let c_value = CString::new(s.as_str()).map_err(|_| invalid("the value contains a NUL byte".into()))?;
            // SAFETY: both are valid NUL-terminated strings; the shim catches every exception.
            match unsafe { sys::gaitopt_option_accepts_string(c_name.as_ptr(), c_value.as_ptr()) } {
                1 => CheckedValue::Str(c_value),
                0 => return Err(invalid(format!("not one of: {}", valid_strings(&c_name)))),
                _ => return Err(invalid("Ipopt's option registry could not be read".into())),
            }
        }
        _ => return Err(invalid("Ipopt 3.11 has no option of that name".into())),
    };
    Ok(CheckedOption { name: c_name, value: checked })
}

/// `i` as an f64 if the conversion is exact.
fn exact_f64(i: i64) -> Option<f64> {
    let x = i as f64;
    (x as i64 == i && x.abs() < 9.2e18).then_some(x)
}

/// `x` as an i64 if it is integral and in range.
fn exact_i64(x: f64) -> Option<i64> {
    (x.fract() == 0.0 && x.abs() < 9.2e18).then_some(x as i64)
}

/// The admissible settings of a string option, for an error message.
fn valid_strings(name: &CStr) -> String {
    let mut buffer = vec![0u8; 1024];
    // SAFETY: name is NUL-terminated; buffer is writable for its full length; the shim writes
    // at most `capacity` bytes and NUL-terminates.
    let len =
        unsafe { sys::gaitopt_option_valid_strings(name.as_ptr(), buffer.as_mut_ptr() as *mut c_char, buffer.len()) };
    if len < 0 {
        return "(the list could not be read)".into();
    }
    let text = CStr::from_bytes_until_nul(&buffer).map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if len as usize >= buffer.len() {
        format!("{text}...")
    } else {
        text
    }
}

/// The admissible range of a numeric option.
struct Range {
    lower: Option<(f64, bool)>,
    upper: Option<(f64, bool)>,
}

impl From<&sys::gaitopt_option_info> for Range {
    fn from(info: &sys::gaitopt_option_info) -> Self {
        Range {
            lower: (info.has_lower != 0).then_some((info.lower, info.lower_strict != 0)),
            upper: (info.has_upper != 0).then_some((info.upper, info.upper_strict != 0)),
        }
    }
}

impl Range {
    /// Ok if `x` is inside, else the reason, e.g. "must be > 0 and <= 1".
    fn check(&self, x: f64) -> Result<(), String> {
        let below = self.lower.is_some_and(|(l, strict)| if strict { x <= l } else { x < l });
        let above = self.upper.is_some_and(|(u, strict)| if strict { x >= u } else { x > u });
        if !below && !above {
            return Ok(());
        }
        let mut parts = Vec::new();
        if let Some((l, strict)) = self.lower {
            parts.push(format!("{} {l}", if strict { ">" } else { ">=" }));
        }
        if let Some((u, strict)) = self.upper {
            parts.push(format!("{} {u}", if strict { "<" } else { "<=" }));
        }
        Err(format!("out of range: must be {}", parts.join(" and ")))
    }
}
