//! A small reader of MATLAB's MAT 5 files (level 5, little-endian), enough for FROST's gait
//! libraries: numeric arrays of any real class (read as `f64`), logical and char arrays, structs
//! and cell arrays, each possibly inside a zlib-compressed (`miCOMPRESSED`) element.
//!
//! Sparse, complex, object and function-handle arrays are kept as [`Value::Unsupported`], so that
//! a file holding one still reads; using such a value is the caller's error to report. Truncated
//! or malformed content is an error naming the file and the variable path where it was found.

use std::io::Read;
use std::path::{Path, PathBuf};

/// Why a MAT file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum Mat5Error {
    /// The file could not be read at all.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file does not start like a MAT 5 file.
    #[error("{file}: not a MAT 5 file: {reason}")]
    NotMat5 {
        /// The file.
        file: PathBuf,
        /// What its header holds instead.
        reason: String,
    },
    /// A data element is truncated, malformed or of a kind this reader does not know.
    #[error("{file}: variable `{variable}`: {reason}")]
    Content {
        /// The file.
        file: PathBuf,
        /// Path of the variable inside the file, e.g. `BE.V{3}.sol`.
        variable: String,
        /// What is wrong.
        reason: String,
    },
}

/// A MATLAB array.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A real numeric or logical array, column-major.
    Numeric(NumericArray),
    /// A char array (its characters column-major, as one string).
    Char {
        /// Dimensions.
        dims: Vec<usize>,
        /// The characters.
        text: String,
    },
    /// A struct array.
    Struct(StructArray),
    /// A cell array, column-major.
    Cell {
        /// Dimensions.
        dims: Vec<usize>,
        /// The cells.
        elements: Vec<Value>,
    },
    /// An array of a kind this reader does not decode (sparse, complex, object, function handle).
    Unsupported {
        /// What it is, e.g. `sparse` or `complex double`.
        kind: String,
    },
}

/// A real numeric array, converted to `f64`.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericArray {
    /// Dimensions (at least two, as MATLAB writes them).
    pub dims: Vec<usize>,
    /// The entries, column-major.
    pub data: Vec<f64>,
    /// Whether MATLAB flagged it logical.
    pub logical: bool,
}

/// A struct array: every element has the same fields.
#[derive(Clone, Debug, PartialEq)]
pub struct StructArray {
    /// Dimensions.
    pub dims: Vec<usize>,
    /// Field names, in the file's order.
    pub fields: Vec<String>,
    /// `elements[e][f]`: field `f` of element `e` (column-major).
    pub elements: Vec<Vec<Value>>,
}

impl StructArray {
    /// Field `name` of element `e`, if the struct has that field and element.
    pub fn get(&self, e: usize, name: &str) -> Option<&Value> {
        let f = self.fields.iter().position(|n| n == name)?;
        self.elements.get(e).map(|element| &element[f])
    }
}

impl Value {
    /// A short description of the value's kind, for messages.
    pub fn kind(&self) -> String {
        let dims = |d: &[usize]| d.iter().map(|n| n.to_string()).collect::<Vec<_>>().join("x");
        match self {
            Value::Numeric(a) if a.logical => format!("{} logical array", dims(&a.dims)),
            Value::Numeric(a) => format!("{} numeric array", dims(&a.dims)),
            Value::Char { dims: d, .. } => format!("{} char array", dims(d)),
            Value::Struct(s) => format!("{} struct array", dims(&s.dims)),
            Value::Cell { dims: d, .. } => format!("{} cell array", dims(d)),
            Value::Unsupported { kind } => format!("{kind} array (not supported by this reader)"),
        }
    }
}

/// The variables of a MAT file, in the file's order.
#[derive(Clone, Debug)]
pub struct MatFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Name and value of every variable.
    pub variables: Vec<(String, Value)>,
}

impl MatFile {
    /// Reads and decodes a whole MAT 5 file.
    pub fn read(path: &Path) -> Result<MatFile, Mat5Error> {
        let bytes = std::fs::read(path).map_err(|source| Mat5Error::Read { file: path.to_path_buf(), source })?;
        Self::from_bytes(&bytes, path)
    }

    /// Decodes the bytes of a MAT 5 file; `path` names it in messages.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<MatFile, Mat5Error> {
        let not_mat5 = |reason: String| Mat5Error::NotMat5 { file: path.to_path_buf(), reason };
        if bytes.len() < HEADER_LEN {
            return Err(not_mat5(format!("{} bytes, shorter than the 128-byte header", bytes.len())));
        }
        if !bytes.starts_with(b"MATLAB 5.0 MAT-file") {
            let shown: String =
                bytes[..20].iter().map(|&b| if b.is_ascii_graphic() { b as char } else { '.' }).collect();
            return Err(not_mat5(format!("the header starts with `{shown}`, not `MATLAB 5.0 MAT-file`")));
        }
        match &bytes[126..128] {
            b"IM" => {}
            b"MI" => return Err(not_mat5("big-endian MAT files are not supported".into())),
            other => return Err(not_mat5(format!("endian indicator {other:?} is neither `IM` nor `MI`"))),
        }
        let version = u16::from_le_bytes([bytes[124], bytes[125]]);
        if version != 0x0100 {
            return Err(not_mat5(format!("version {version:#06x}, expected 0x0100 (MAT 5; v7.3 files are HDF5)")));
        }
        let mut variables = Vec::new();
        let mut cursor = Cursor { bytes, pos: HEADER_LEN };
        while cursor.pos < bytes.len() {
            let at = format!("(element {} at byte {})", variables.len(), cursor.pos);
            let content =
                |variable: String, reason: String| Mat5Error::Content { file: path.to_path_buf(), variable, reason };
            let (kind, data) = cursor.element().map_err(|reason| content(at.clone(), reason))?;
            let inflated;
            let (kind, data) = if kind == MI_COMPRESSED {
                inflated = inflate(data).map_err(|reason| content(at.clone(), reason))?;
                let mut inner = Cursor { bytes: &inflated, pos: 0 };
                let (kind, data) = inner.element().map_err(|reason| content(at.clone(), reason))?;
                (kind, data.to_vec())
            } else {
                (kind, data.to_vec())
            };
            if kind != MI_MATRIX {
                return Err(content(at, format!("a top-level element of data type {kind}, expected miMATRIX (14)")));
            }
            let (name, value) = matrix(&data, "").map_err(|(variable, reason)| content(variable, reason))?;
            variables.push((name, value));
        }
        Ok(MatFile { path: path.to_path_buf(), variables })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Value> {
        self.variables.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

const HEADER_LEN: usize = 128;
const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;

/// The largest inflated element accepted (a guard against a corrupt or hostile length).
const MAX_INFLATED: u64 = 1 << 31;

fn inflate(data: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    flate2::read::ZlibDecoder::new(data)
        .take(MAX_INFLATED)
        .read_to_end(&mut out)
        .map_err(|e| format!("compressed element cannot be inflated (truncated or corrupt): {e}"))?;
    Ok(out)
}

/// Reads data elements from a byte run.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn u32_at(&self, at: usize) -> Option<u32> {
        self.bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// The next element's data type and data; moves past it and its padding to 8 bytes.
    fn element(&mut self) -> Result<(u32, &'a [u8]), String> {
        let start = self.pos;
        let remaining = self.bytes.len() - start;
        let first = self.u32_at(start).ok_or_else(|| format!("truncated: a tag needs 4 bytes, {remaining} remain"))?;
        if first >> 16 != 0 {
            // Small data element: size in the upper half, type in the lower, data in the next 4 bytes.
            let (kind, n) = (first & 0xffff, (first >> 16) as usize);
            if n > 4 || remaining < 8 {
                return Err(format!("truncated or malformed small element at byte {start} ({n} bytes)"));
            }
            self.pos = start + 8;
            return Ok((kind, &self.bytes[start + 4..start + 4 + n]));
        }
        let n = self
            .u32_at(start + 4)
            .ok_or_else(|| format!("truncated: an 8-byte tag at byte {start}, {remaining} remain"))?
            as usize;
        let end = start + 8 + n;
        if end > self.bytes.len() {
            return Err(format!(
                "truncated: the element at byte {start} declares {n} bytes of data, only {} remain",
                remaining - 8
            ));
        }
        // Compressed elements are not padded; everything else is, to a multiple of 8.
        self.pos = if first == MI_COMPRESSED { end } else { end.div_ceil(8) * 8 }.min(self.bytes.len());
        Ok((first, &self.bytes[start + 8..end]))
    }

    /// The next element, which must be of type `want` (named `what` in messages).
    fn expect(&mut self, want: &[u32], what: &str) -> Result<&'a [u8], String> {
        let (kind, data) = self.element().map_err(|e| format!("{what}: {e}"))?;
        if want.contains(&kind) {
            Ok(data)
        } else {
            Err(format!("{what}: data type {kind}, expected one of {want:?}"))
        }
    }
}

type Located<T> = Result<T, (String, String)>;

fn class_name(class: u8) -> &'static str {
    match class {
        1 => "cell",
        2 => "struct",
        3 => "object",
        4 => "char",
        5 => "sparse",
        6 => "double",
        7 => "single",
        8 => "int8",
        9 => "uint8",
        10 => "int16",
        11 => "uint16",
        12 => "int32",
        13 => "uint32",
        14 => "int64",
        15 => "uint64",
        16 => "function handle",
        17 => "opaque",
        _ => "unknown class",
    }
}

/// Decodes the data of one miMATRIX element whose parent is at `parent` (a variable path);
/// returns its name and value.
fn matrix(data: &[u8], parent: &str) -> Located<(String, Value)> {
    if data.is_empty() {
        // An empty miMATRIX stands for an empty double array.
        return Ok((String::new(), Value::Numeric(NumericArray { dims: vec![0, 0], data: vec![], logical: false })));
    }
    let mut c = Cursor { bytes: data, pos: 0 };
    let at = |reason: String| (if parent.is_empty() { "(unnamed)".to_string() } else { parent.to_string() }, reason);
    let flags = c.expect(&[MI_UINT32], "array flags").map_err(at)?;
    if flags.len() < 8 {
        return Err(at(format!("array flags have {} bytes, expected 8", flags.len())));
    }
    let (class, complex, logical) = (flags[0], flags[1] & 0x08 != 0, flags[1] & 0x02 != 0);
    let dims: Vec<usize> = numbers(c.expect(&[MI_INT32], "dimensions").map_err(at)?, MI_INT32)
        .map_err(at)?
        .into_iter()
        .map(|d| d as usize)
        .collect();
    let name_bytes = c.expect(&[MI_INT8, MI_UINT8], "array name").map_err(at)?;
    let name = String::from_utf8_lossy(name_bytes).into_owned();
    let path = if parent.is_empty() { name.clone() } else { parent.to_string() };
    let at = |reason: String| (path.clone(), reason);
    let count: usize = dims.iter().product();
    let value = match class {
        6..=15 if complex => Value::Unsupported { kind: format!("complex {}", class_name(class)) },
        6..=15 => {
            let (kind, real) = c.element().map_err(|e| at(format!("real part: {e}")))?;
            let values = numbers(real, kind).map_err(|e| at(format!("real part: {e}")))?;
            if values.len() != count {
                return Err(at(format!("{} entries for dimensions {dims:?} ({count})", values.len())));
            }
            Value::Numeric(NumericArray { dims, data: values, logical })
        }
        4 => {
            let (kind, raw) = c.element().map_err(|e| at(format!("characters: {e}")))?;
            let text = match kind {
                MI_UTF8 | MI_UINT8 | MI_INT8 => String::from_utf8_lossy(raw).into_owned(),
                MI_UINT16 | MI_UTF16 => {
                    let units: Vec<u16> = raw.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
                    String::from_utf16_lossy(&units)
                }
                other => return Err(at(format!("characters of data type {other}, expected text"))),
            };
            Value::Char { dims, text }
        }
        2 => {
            let length = numbers(c.expect(&[MI_INT32], "field name length").map_err(at)?, MI_INT32).map_err(at)?;
            let length = match length[..] {
                [l] if l > 0.0 => l as usize,
                _ => return Err(at(format!("field name length {length:?} is not one positive number"))),
            };
            let raw = c.expect(&[MI_INT8, MI_UINT8], "field names").map_err(at)?;
            if raw.len() % length != 0 {
                return Err(at(format!("{} bytes of field names, not a multiple of {length}", raw.len())));
            }
            let fields: Vec<String> = raw
                .chunks(length)
                .map(|chunk| {
                    let end = chunk.iter().position(|&b| b == 0).unwrap_or(chunk.len());
                    String::from_utf8_lossy(&chunk[..end]).into_owned()
                })
                .collect();
            let mut elements = Vec::with_capacity(count);
            for e in 0..count {
                let mut values = Vec::with_capacity(fields.len());
                for field in &fields {
                    let element_path =
                        if count == 1 { format!("{path}.{field}") } else { format!("{path}({}).{field}", e + 1) };
                    let inner = c.expect(&[MI_MATRIX], "field").map_err(|reason| (element_path.clone(), reason))?;
                    values.push(matrix(inner, &element_path)?.1);
                }
                elements.push(values);
            }
            Value::Struct(StructArray { dims, fields, elements })
        }
        1 => {
            let mut elements = Vec::with_capacity(count);
            for e in 0..count {
                let element_path = format!("{path}{{{}}}", e + 1);
                let inner = c.expect(&[MI_MATRIX], "cell").map_err(|reason| (element_path.clone(), reason))?;
                elements.push(matrix(inner, &element_path)?.1);
            }
            Value::Cell { dims, elements }
        }
        other => Value::Unsupported { kind: class_name(other).into() },
    };
    Ok((name, value))
}

/// The entries of a numeric data element of type `kind`, as `f64`.
fn numbers(raw: &[u8], kind: u32) -> Result<Vec<f64>, String> {
    let size = match kind {
        MI_INT8 | MI_UINT8 => 1,
        MI_INT16 | MI_UINT16 => 2,
        MI_INT32 | MI_UINT32 | MI_SINGLE => 4,
        MI_DOUBLE | MI_INT64 | MI_UINT64 => 8,
        other => return Err(format!("data type {other} is not numeric")),
    };
    if raw.len() % size != 0 {
        return Err(format!("{} bytes of data type {kind}, not a multiple of {size}", raw.len()));
    }
    let word = |b: &[u8]| -> [u8; 8] {
        let mut w = [0u8; 8];
        w[..b.len()].copy_from_slice(b);
        w
    };
    Ok(raw
        .chunks_exact(size)
        .map(|b| {
            let w = word(b);
            match kind {
                MI_INT8 => b[0] as i8 as f64,
                MI_UINT8 => b[0] as f64,
                MI_INT16 => i16::from_le_bytes([w[0], w[1]]) as f64,
                MI_UINT16 => u16::from_le_bytes([w[0], w[1]]) as f64,
                MI_INT32 => i32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                MI_UINT32 => u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                MI_SINGLE => f32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
                MI_INT64 => i64::from_le_bytes(w) as f64,
                MI_UINT64 => u64::from_le_bytes(w) as f64,
                _ => f64::from_le_bytes(w),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One element: tag, data, padding to 8 bytes.
    fn element(kind: u32, data: &[u8]) -> Vec<u8> {
        let mut out = kind.to_le_bytes().to_vec();
        out.extend((data.len() as u32).to_le_bytes());
        out.extend(data);
        while out.len() % 8 != 0 {
            out.push(0);
        }
        out
    }

    fn matrix_element(class: u8, dims: &[i32], name: &str, body: &[u8]) -> Vec<u8> {
        let mut data = element(MI_UINT32, &[class, 0, 0, 0, 0, 0, 0, 0]);
        data.extend(element(MI_INT32, &dims.iter().flat_map(|d| d.to_le_bytes()).collect::<Vec<_>>()));
        data.extend(element(MI_INT8, name.as_bytes()));
        data.extend(body);
        element(MI_MATRIX, &data)
    }

    fn header() -> Vec<u8> {
        let mut h = b"MATLAB 5.0 MAT-file, test".to_vec();
        h.resize(124, b' ');
        h.extend([0x00, 0x01, b'I', b'M']);
        h
    }

    fn doubles(values: &[f64]) -> Vec<u8> {
        element(MI_DOUBLE, &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>())
    }

    /// A struct `s` with fields `a` (1x3 double) and `c` (a 1x1 cell holding "hi"), compressed.
    fn sample() -> Vec<u8> {
        use std::io::Write;
        let a = matrix_element(6, &[1, 3], "", &doubles(&[1.0, -2.5, 3.0]));
        let hi = matrix_element(4, &[1, 2], "", &element(MI_UINT16, &[b'h', 0, b'i', 0]));
        let c = matrix_element(1, &[1, 1], "", &hi);
        let mut body = element(MI_INT32, &2i32.to_le_bytes()); // a small element would do too
        body.extend(element(MI_INT8, b"a\0c\0"));
        body.extend(a);
        body.extend(c);
        let s = matrix_element(2, &[1, 1], "s", &body);
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&s).unwrap();
        let compressed = z.finish().unwrap();
        let mut file = header();
        file.extend(MI_COMPRESSED.to_le_bytes());
        file.extend((compressed.len() as u32).to_le_bytes());
        file.extend(compressed);
        file
    }

    #[test]
    fn a_compressed_struct_with_a_cell_and_numbers_reads_back() {
        let mat = MatFile::from_bytes(&sample(), Path::new("t.mat")).unwrap();
        let Some(Value::Struct(s)) = mat.variable("s") else { panic!("no struct s: {:?}", mat.variables) };
        assert_eq!(s.fields, ["a", "c"]);
        let Some(Value::Numeric(a)) = s.get(0, "a") else { panic!() };
        assert_eq!((a.dims.clone(), a.data.clone()), (vec![1, 3], vec![1.0, -2.5, 3.0]));
        let Some(Value::Cell { elements, .. }) = s.get(0, "c") else { panic!() };
        assert_eq!(elements[0], Value::Char { dims: vec![1, 2], text: "hi".into() });
    }

    #[test]
    fn truncated_and_foreign_files_are_refused_with_the_reason() {
        let bytes = sample();
        let err = MatFile::from_bytes(&bytes[..bytes.len() - 10], Path::new("t.mat")).unwrap_err().to_string();
        assert!(err.starts_with("t.mat: variable `(element 0 at byte 128)`: truncated"), "{err}");
        let err = MatFile::from_bytes(b"{\"not\": \"a mat file\"}", Path::new("t.json")).unwrap_err().to_string();
        assert!(err.contains("t.json: not a MAT 5 file"), "{err}");
        let mut text = b"plain text that is long enough to fill a MAT header".repeat(4);
        text.truncate(200);
        let err = MatFile::from_bytes(&text, Path::new("t.txt")).unwrap_err().to_string();
        assert!(err.contains("not `MATLAB 5.0 MAT-file`"), "{err}");
    }

    #[test]
    fn a_numeric_array_whose_size_disagrees_with_its_dimensions_is_named() {
        let mut file = header();
        file.extend(matrix_element(6, &[2, 2], "m", &doubles(&[1.0, 2.0, 3.0])));
        let err = MatFile::from_bytes(&file, Path::new("t.mat")).unwrap_err().to_string();
        assert_eq!(err, "t.mat: variable `m`: 3 entries for dimensions [2, 2] (4)");
    }

    #[test]
    fn sparse_arrays_are_kept_as_unsupported() {
        let mut file = header();
        file.extend(matrix_element(5, &[2, 2], "sp", &[]));
        let mat = MatFile::from_bytes(&file, Path::new("t.mat")).unwrap();
        assert_eq!(mat.variable("sp"), Some(&Value::Unsupported { kind: "sparse".into() }));
    }
}
