#include "infermod/reconstruct/option_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/detail/json_access.h"
#include "infermod/base/error.h"
#include "reconstruct/detail/option_entry.h"

namespace infermod {
namespace {

using detail::Entry;
using detail::number_text;

const std::vector<Entry>& entries() { return detail::option_entries(); }

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

const Entry& entry(const std::string& key) {
  for (const Entry& e : entries())
    if (e.info.key == key) return e;
  std::string nearest;
  std::size_t best = 4;
  const std::string name = key.substr(key.find('.') == std::string::npos ? 0 : key.find('.') + 1);
  for (const Entry& e : entries()) {
    const std::string& k = e.info.key;
    const std::size_t d = std::min(edit_distance(key, k), edit_distance(name, k.substr(k.find('.') == std::string::npos ? 0 : k.find('.') + 1)));
    if (d < best) best = d, nearest = k;
  }
  throw Error("unknown reconstruct option '" + key + "'" + (nearest.empty() ? "" : "; did you mean " + nearest + "?") +
              " (infermod reconstruct --list-options lists them all)");
}

bool parse_number(const std::string& text, double& x) {
  if (text.empty()) return false;
  char* end = nullptr;
  x = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(x);
}

std::vector<double> parse_numbers(const std::string& key, const std::string& text) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    double x = 0.0;
    INFERMOD_CHECK(parse_number(item, x), "option " << key << ": '" << item << "' is not a number");
    out.push_back(x);
  }
  return out;
}

OptionValue value_of_json(const nlohmann::json& v, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return std::vector<double>{};
  if (v.is_array()) {
    std::vector<double> list;
    for (const auto& x : v) {
      INFERMOD_CHECK(x.is_number(), where << ": expected numbers, got " << x.dump());
      list.push_back(x.get<double>());
    }
    return list;
  }
  throw Error(where + ": expected a value, got " + v.dump());
}

}  // namespace

void apply_options_json(ReconstructOptions& options, const std::string& text, const std::string& what) {
  const nlohmann::json j = detail::parse_json_text(text, what);
  INFERMOD_CHECK(j.is_object(), what << ": expected a JSON object of options");
  if (auto p = j.find("preset"); p != j.end()) {
    INFERMOD_CHECK(p->is_string(), what << ": preset: expected a name");
    options = reconstruct_preset(p->get<std::string>());
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "preset") continue;
    try {
      if (it.value().is_object()) {
        for (auto field = it.value().begin(); field != it.value().end(); ++field) {
          const std::string key = it.key() + "." + field.key();
          set_option(options, key, value_of_json(field.value(), key));
        }
      } else {
        set_option(options, it.key(), value_of_json(it.value(), it.key()));
      }
    } catch (const Error& e) {
      throw Error(what + ": " + e.what());
    }
  }
}

std::vector<OptionInfo> option_table() {
  std::vector<OptionInfo> out;
  for (const Entry& e : entries()) out.push_back(e.info);
  return out;
}

OptionInfo option_info(const std::string& key) { return entry(key).info; }

OptionValue get_option(const ReconstructOptions& options, const std::string& key) { return entry(key).get(options); }

void set_option(ReconstructOptions& options, const std::string& key, const OptionValue& value) { entry(key).set(options, value); }

void set_option_text(ReconstructOptions& options, const std::string& key, const std::string& text) {
  const Entry& e = entry(key);
  switch (e.info.type) {
    case OptionType::Flag: {
      const bool yes = text == "true" || text == "1" || text == "on" || text == "yes";
      const bool no = text == "false" || text == "0" || text == "off" || text == "no";
      INFERMOD_CHECK(yes || no, "option " << key << " takes true or false, got '" << text << "'");
      return e.set(options, yes);
    }
    case OptionType::Integer: {
      double x = 0.0;
      INFERMOD_CHECK(parse_number(text, x) && std::floor(x) == x, "option " << key << " takes a whole number, got '" << text << "'");
      return e.set(options, static_cast<std::int64_t>(x));
    }
    case OptionType::Real: {
      double x = 0.0;
      INFERMOD_CHECK(parse_number(text, x), "option " << key << " takes a number, got '" << text << "'");
      return e.set(options, x);
    }
    case OptionType::Choice: return e.set(options, text);
    case OptionType::RealList: return e.set(options, parse_numbers(key, text));
    case OptionType::Point: return e.set(options, text == "none" ? std::vector<double>{} : parse_numbers(key, text));
  }
}

std::string option_text(const OptionValue& value) {
  struct Text {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(const std::vector<double>& v) const {
      std::string out;
      for (const double x : v) out += (out.empty() ? "" : ",") + number_text(x);
      return out;
    }
  };
  return std::visit(Text{}, value);
}

const char* option_type_name(OptionType type) {
  switch (type) {
    case OptionType::Flag: return "flag";
    case OptionType::Integer: return "integer";
    case OptionType::Real: return "number";
    case OptionType::Choice: return "choice";
    case OptionType::RealList: return "numbers";
    case OptionType::Point: return "point";
  }
  return "";
}

std::vector<std::string> changed_options(const ReconstructOptions& a, const ReconstructOptions& b) {
  std::vector<std::string> out;
  for (const Entry& e : entries())
    if (e.get(a) != e.get(b)) out.push_back(e.info.key);
  return out;
}

void check_option_ranges(const ReconstructOptions& options) {
  ReconstructOptions scratch = options;
  for (const Entry& e : entries()) e.set(scratch, e.get(options));
}

std::vector<UserOption> user_options() {
  return {{"seed", "seed"},
          {"viewpoint", "prepare.viewpoint"},
          {"use_viewpoint", "prepare.use_viewpoint"},
          {"noise", "prepare.noise"},
          {"ground", "prepare.ground"},
          {"normal_neighbors", "prepare.normal_neighbors"},
          {"delta_fraction", "templates.delta_fraction"},
          {"scales", "search.scales"},
          {"max_objects", "search.max_objects"},
          {"removal", "remove.mode"},
          {"build_solids", "solid.build"}};
}

}  // namespace infermod
