/* Argument reading and error messages shared by the bundle's styles, in LIGGGHTS's
   style: every message starts with the style and its ID, names the keyword and quotes
   the value, e.g. "Fix lbm/fluid (id lb): keyword 'dx' must be positive (got -1)". */
#ifndef FLUIDS_STYLE_ARGS_H
#define FLUIDS_STYLE_ARGS_H

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "error.h"
#include "lammps.h"

namespace FluidsBundle {

class StyleArgs {
 public:
  // prefix: "Fix lbm/fluid (id lb)" or "Pair sphdem"
  StyleArgs(LAMMPS_NS::LAMMPS *lmp, std::string prefix, int narg = 0, char **arg = nullptr)
      : lmp_(lmp), prefix_(std::move(prefix)), narg_(narg), arg_(arg) {}

  [[noreturn]] void fail(const char *fmt, ...) const __attribute__((format(printf, 2, 3))) {
    char body[900];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(body, sizeof(body), fmt, ap);
    va_end(ap);
    char msg[1024];
    std::snprintf(msg, sizeof(msg), "%s: %s", prefix_.c_str(), body);
    lmp_->error->all(FLERR, msg);
    __builtin_unreachable();
  }

  // the value of keyword `key` at arg[iarg], as a finite number: every numeric keyword of the
  // bundle's styles goes through here (or positive()/whole()), so nan and inf are refused once
  double number(int iarg, const char *key) const {
    if (iarg >= narg_) fail("keyword '%s' needs a value", key);
    char *end = nullptr;
    const double v = std::strtod(arg_[iarg], &end);
    if (end == arg_[iarg] || *end != '\0') fail("keyword '%s' needs a number (got '%s')", key, arg_[iarg]);
    // strtod reads "inf" and "nan" (and overflows to inf): no keyword of the bundle takes them,
    // and a non-finite value would pass every range check below and fail much later
    if (!std::isfinite(v)) fail("keyword '%s' needs a finite number (got '%s')", key, arg_[iarg]);
    return v;
  }
  double positive(int iarg, const char *key) const {
    const double v = number(iarg, key);
    if (!(v > 0.0)) fail("keyword '%s' must be positive (got %s)", key, arg_[iarg]);
    return v;
  }
  int whole(int iarg, const char *key) const {
    const double v = number(iarg, key);
    if (v < 1 || v != std::floor(v)) fail("keyword '%s' needs a whole number >= 1 (got %s)", key, arg_[iarg]);
    return static_cast<int>(v);
  }
  // the word at arg[iarg], or an error naming what keyword `key` needs
  const char *word(int iarg, const char *key, const char *what) const {
    if (iarg >= narg_) fail("keyword '%s' needs %s", key, what);
    return arg_[iarg];
  }

 private:
  LAMMPS_NS::LAMMPS *lmp_;
  std::string prefix_;
  int narg_;
  char **arg_;
};

inline std::string fix_prefix(const char *style, const char *id) {
  return std::string("Fix ") + style + " (id " + id + ")";
}

}  // namespace FluidsBundle

#endif
