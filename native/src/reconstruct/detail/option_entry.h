#pragma once
// The option table's entries (option_table.cpp, option_entries.cpp): one per option, each with
// the accessor of its field, its range, and the conversions from an OptionValue.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/reconstruct/option_table.h"

namespace infermod::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The shortest text that reads back as the same double; whole numbers without an exponent.
inline std::string number_text(double x) {
  char buf[40];
  if (std::isfinite(x) && std::floor(x) == x && std::abs(x) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

/// An interval of allowed numbers.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  bool contains(double x) const {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string text() const {
    if (lo == -kInf && hi == kInf) return "any";
    if (hi == kInf) return (lo_open ? "> " : ">= ") + number_text(lo);
    if (lo == -kInf) return (hi_open ? "< " : "<= ") + number_text(hi);
    return (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
  }
};

inline Range any() { return {}; }
inline Range at_least(double lo) { return {lo, kInf, false, false}; }
inline Range above(double lo) { return {lo, kInf, true, false}; }
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Range half_open(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
inline Range open(double lo, double hi) { return {lo, hi, true, true}; }

struct Entry {
  OptionInfo info;
  std::function<OptionValue(const ReconstructOptions&)> get;
  std::function<void(ReconstructOptions&, const OptionValue&)> set;
};

[[noreturn]] inline void wrong_type(const std::string& key, const char* expected) {
  throw Error("option " + key + " takes " + expected);
}

inline double as_real(const std::string& key, const OptionValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  wrong_type(key, "a number");
}

inline std::int64_t as_integer(const std::string& key, const OptionValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  if (const auto* d = std::get_if<double>(&v); d && std::isfinite(*d) && std::floor(*d) == *d && std::abs(*d) < 9e15)
    return static_cast<std::int64_t>(*d);
  wrong_type(key, "a whole number");
}

inline void check_range(const std::string& key, const Range& r, double x) {
  INFERMOD_CHECK(r.contains(x), "option " << key << " must be " << (r.text() == "any" ? std::string("finite") : "in " + r.text())
                                          << ", got " << number_text(x));
}

template <typename Field>
Entry flag(const char* key, Field field, const char* doc) {
  return {{key, OptionType::Flag, "true|false", doc, {}},
          [field](const ReconstructOptions& o) { return OptionValue(static_cast<bool>(field(o))); },
          [field, k = std::string(key)](ReconstructOptions& o, const OptionValue& v) {
            const auto* b = std::get_if<bool>(&v);
            if (!b) wrong_type(k, "true or false");
            field(o) = *b;
          }};
}

template <typename Field>
Entry integer(const char* key, Field field, Range r, const char* doc) {
  return {{key, OptionType::Integer, r.text(), doc, {}},
          [field](const ReconstructOptions& o) { return OptionValue(static_cast<std::int64_t>(field(o))); },
          [field, r, k = std::string(key)](ReconstructOptions& o, const OptionValue& v) {
            const std::int64_t x = as_integer(k, v);
            check_range(k, r, static_cast<double>(x));
            field(o) = static_cast<std::remove_reference_t<decltype(field(o))>>(x);
          }};
}

template <typename Field>
Entry real(const char* key, Field field, Range r, const char* doc) {
  return {{key, OptionType::Real, r.text(), doc, {}},
          [field](const ReconstructOptions& o) { return OptionValue(static_cast<double>(field(o))); },
          [field, r, k = std::string(key)](ReconstructOptions& o, const OptionValue& v) {
            const double x = as_real(k, v);
            check_range(k, r, x);
            field(o) = static_cast<std::remove_reference_t<decltype(field(o))>>(x);
          }};
}

template <typename Enum, typename Field>
Entry choice(const char* key, Field field, std::vector<std::pair<std::string, Enum>> names, const char* doc) {
  OptionInfo info{key, OptionType::Choice, "", doc, {}};
  for (const auto& n : names) info.choices.push_back(n.first), info.range += (info.range.empty() ? "" : "|") + n.first;
  return {info,
          [field, names](const ReconstructOptions& o) {
            for (const auto& [name, value] : names)
              if (value == field(o)) return OptionValue(name);
            return OptionValue(std::string());
          },
          [field, names, info](ReconstructOptions& o, const OptionValue& v) {
            const auto* s = std::get_if<std::string>(&v);
            if (!s) wrong_type(info.key, ("one of " + info.range).c_str());
            for (const auto& [name, value] : names)
              if (name == *s) return void(field(o) = value);
            throw Error("option " + info.key + " must be one of " + info.range + ", got '" + *s + "'");
          }};
}

template <typename Field>
Entry real_list(const char* key, Field field, Range element, bool may_be_empty, const char* doc) {
  return {{key, OptionType::RealList, "numbers " + element.text() + (may_be_empty ? "" : ", at least one"), doc, {}},
          [field](const ReconstructOptions& o) { return OptionValue(std::vector<double>(field(o).begin(), field(o).end())); },
          [field, element, may_be_empty, k = std::string(key)](ReconstructOptions& o, const OptionValue& v) {
            const auto* list = std::get_if<std::vector<double>>(&v);
            if (!list) wrong_type(k, "a list of numbers");
            INFERMOD_CHECK(may_be_empty || !list->empty(), "option " << k << " needs at least one number");
            for (const double x : *list) check_range(k, element, x);
            field(o) = *list;
          }};
}

template <typename Field>
Entry point(const char* key, Field field, const char* doc) {
  return {{key, OptionType::Point, "x,y,z or none", doc, {}},
          [field](const ReconstructOptions& o) {
            const auto& p = field(o);
            return OptionValue(p ? std::vector<double>{(*p).x(), (*p).y(), (*p).z()} : std::vector<double>{});
          },
          [field, k = std::string(key)](ReconstructOptions& o, const OptionValue& v) {
            const auto* list = std::get_if<std::vector<double>>(&v);
            if (!list) wrong_type(k, "three numbers x,y,z or none");
            if (list->empty()) return field(o).reset();
            INFERMOD_CHECK(list->size() == 3 && std::all_of(list->begin(), list->end(), [](double x) { return std::isfinite(x); }),
                           "option " << k << " takes three finite numbers x,y,z or none");
            field(o) = Eigen::Vector3f(static_cast<float>((*list)[0]), static_cast<float>((*list)[1]), static_cast<float>((*list)[2]));
          }};
}

/// Every option's entry, in table order (option_entries.cpp).
const std::vector<Entry>& option_entries();

}  // namespace infermod::detail
