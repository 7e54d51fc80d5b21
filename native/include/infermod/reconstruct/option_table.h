#pragma once
// Every Reconstruct option by name ("stage.name"), with its type, range and meaning: the one
// list the CLI's --set, --options and --list-options, the Python API's options and
// docs/options.md all come from.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "infermod/reconstruct/reconstruct_options.h"

namespace infermod {

enum class OptionType {
  Flag,      ///< true or false
  Integer,
  Real,
  Choice,    ///< one of OptionInfo::choices
  RealList,  ///< numbers separated by commas
  Point,     ///< three numbers x,y,z, or none
};

/// A value of any option type; a Point is 3 numbers, or none as an empty list.
using OptionValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

struct OptionInfo {
  std::string key;                   ///< "search.ring"
  OptionType type = OptionType::Real;
  std::string range;                 ///< e.g. "[0, 1]", "> 0", "surface|box"
  std::string doc;                   ///< one line
  std::vector<std::string> choices;  ///< Choice only
};

/// Every option, stage by stage (templates, prepare, calibrate, search, structure, verify,
/// compete, sweep, remove, solid, then seed).
std::vector<OptionInfo> option_table();
/// The option of that key. Throws Error for an unknown key, naming the nearest known ones.
OptionInfo option_info(const std::string& key);

OptionValue get_option(const ReconstructOptions& options, const std::string& key);
/// Sets an option; an integer given for a real is taken as a real. Throws Error naming the key
/// for an unknown key, a value of another type or one out of range.
void set_option(ReconstructOptions& options, const std::string& key, const OptionValue& value);
/// set_option from text: "true"/"false" (also 1/0, on/off), numbers, a choice's name,
/// "a,b,c" for lists and points, "none" for no point.
void set_option_text(ReconstructOptions& options, const std::string& key, const std::string& text);
/// A value as set_option_text reads it.
std::string option_text(const OptionValue& value);
const char* option_type_name(OptionType type);

/// The keys whose values differ between a and b, in table order.
std::vector<std::string> changed_options(const ReconstructOptions& a, const ReconstructOptions& b);

/// Applies an options file's JSON text: {"preset": NAME, "stage": {"name": value, ...}} or flat
/// {"stage.name": value}; a preset given there is applied first. Throws Error naming what (the
/// file) and the key for an unknown key or a bad value.
void apply_options_json(ReconstructOptions& options, const std::string& text, const std::string& what);

/// Throws Error naming the first option out of its range.
void check_option_ranges(const ReconstructOptions& options);

/// The options a user most often sets: a short name (a CLI flag --name, a Python keyword) for
/// an option of the table.
struct UserOption {
  std::string name;  ///< "max_objects"
  std::string key;   ///< "search.max_objects"
};
std::vector<UserOption> user_options();

}  // namespace infermod
