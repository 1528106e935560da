// The part of gaitopt's Ipopt layer that needs Ipopt's C++ interface (read-only access to the
// registry of Ipopt's options) or the dynamic linker (the BLAS thread count). Every function catches every C++ exception, so none unwinds into
// Rust. Callers serialise the calls (gaitopt holds its global Ipopt lock around them).
#include "ipopt_shim.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "IpIpoptApplication.hpp"
#include "IpRegOptions.hpp"

namespace {

// The registry an IpoptApplication fills on construction, built once. An application built
// without console output prints nothing.
Ipopt::SmartPtr<Ipopt::RegisteredOptions> &registry() {
  static Ipopt::SmartPtr<Ipopt::RegisteredOptions> options = [] {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false, false);
    return app->RegOptions();
  }();
  return options;
}

Ipopt::SmartPtr<const Ipopt::RegisteredOption> lookup(const char *name) {
  return registry()->GetOption(std::string(name));
}

}  // namespace

extern "C" int gaitopt_option_info(const char *name, struct gaitopt_option_info *info) {
  try {
    std::memset(info, 0, sizeof *info);
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = lookup(name);
    if (Ipopt::IsNull(option)) {
      info->kind = GAITOPT_OPTION_UNKNOWN;
      return 1;
    }
    info->unsupported = option->ShortDescription().find("Unsupported") != std::string::npos ? 1 : 0;
    switch (option->Type()) {
      case Ipopt::OT_Number:
        info->kind = GAITOPT_OPTION_NUMBER;
        if (option->HasLower()) {
          info->has_lower = 1;
          info->lower_strict = option->LowerStrict() ? 1 : 0;
          info->lower = option->LowerNumber();
        }
        if (option->HasUpper()) {
          info->has_upper = 1;
          info->upper_strict = option->UpperStrict() ? 1 : 0;
          info->upper = option->UpperNumber();
        }
        break;
      case Ipopt::OT_Integer:
        info->kind = GAITOPT_OPTION_INTEGER;
        if (option->HasLower()) {
          info->has_lower = 1;
          info->lower = option->LowerInteger();
        }
        if (option->HasUpper()) {
          info->has_upper = 1;
          info->upper = option->UpperInteger();
        }
        break;
      case Ipopt::OT_String:
        info->kind = GAITOPT_OPTION_STRING;
        break;
      default:
        info->kind = GAITOPT_OPTION_UNKNOWN;
        break;
    }
    return 1;
  } catch (...) {
    return 0;
  }
}

extern "C" int gaitopt_option_accepts_string(const char *name, const char *value) {
  try {
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = lookup(name);
    if (Ipopt::IsNull(option) || option->Type() != Ipopt::OT_String) {
      return -1;
    }
    return option->IsValidStringSetting(std::string(value)) ? 1 : 0;
  } catch (...) {
    return -1;
  }
}

extern "C" long gaitopt_option_valid_strings(const char *name, char *buffer, size_t capacity) {
  try {
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = lookup(name);
    if (Ipopt::IsNull(option) || option->Type() != Ipopt::OT_String) {
      return -1;
    }
    std::string list;
    const std::vector<Ipopt::RegisteredOption::string_entry> entries = option->GetValidStrings();
    for (const Ipopt::RegisteredOption::string_entry &entry : entries) {
      if (!list.empty()) {
        list += ", ";
      }
      list += entry.value_;
    }
    if (capacity > 0) {
      size_t copied = list.size() < capacity - 1 ? list.size() : capacity - 1;
      std::memcpy(buffer, list.data(), copied);
      buffer[copied] = '\0';
    }
    return static_cast<long>(list.size());
  } catch (...) {
    return -1;
  }
}

extern "C" int gaitopt_single_threaded_blas(void) {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr || std::getenv("OMP_NUM_THREADS") != nullptr) {
    return 0;
  }
  // OpenBLAS is loaded with Ipopt (through MUMPS) when it is the BLAS alternative; otherwise the
  // symbol is absent and the BLAS is left as it is.
  void *symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  if (symbol == nullptr) {
    return 0;
  }
  reinterpret_cast<void (*)(int)>(symbol)(1);
  return 1;
}
