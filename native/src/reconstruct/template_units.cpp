#include "infermod/reconstruct/template_units.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

#include "infermod/base/error.h"

namespace infermod {
namespace {

struct NamedUnit {
  const char* name;
  const char* long_name;
  double meters;
};

// The order is the search order of template_units_from_size: shrinking first (a template in
// millimeters beside a cloud in meters is the common case), then growing.
const std::vector<NamedUnit>& named_units() {
  static const std::vector<NamedUnit> units = {
      {"mm", "millimeters", 0.001}, {"cm", "centimeters", 0.01}, {"in", "inches", 0.0254}, {"dm", "decimeters", 0.1},
      {"ft", "feet", 0.3048},       {"m", "meters", 1.0},
  };
  return units;
}

bool fits(double diameter, double extent, double spacing) {
  return diameter <= kMaxTemplateToExtent * extent && diameter >= kMinTemplateSpacings * spacing;
}

std::string long_name_of(const std::string& unit) {
  for (const auto& u : named_units())
    if (unit == u.name) return u.long_name;
  return unit;
}

}  // namespace

TemplateUnits parse_template_units(const std::string& text) {
  for (const auto& u : named_units())
    if (text == u.name) return {u.meters, UnitSource::Given, u.name};
  char* end = nullptr;
  const double f = std::strtod(text.c_str(), &end);
  INFERMOD_CHECK(!text.empty() && end == text.c_str() + text.size() && std::isfinite(f) && f > 0,
                 "template units: expected m, dm, cm, mm, in, ft or a positive factor, got '" << text << "'");
  return {f, UnitSource::Given, ""};
}

TemplateUnits template_units_from_size(const std::string& name, double diameter, double extent, double spacing) {
  INFERMOD_CHECK(diameter > 0 && std::isfinite(diameter), "template " << name << " has no size (all its vertices coincide)");
  INFERMOD_CHECK(extent > 0 && std::isfinite(extent), "the cloud has no extent (all its points coincide): no template can be recognized in it");
  if (fits(diameter, extent, spacing)) return {1.0, UnitSource::Same, ""};
  for (const auto& u : named_units())
    if (fits(diameter * u.meters, extent, spacing)) return {u.meters, UnitSource::Size, u.name};
  // The cloud may be the one in millimeters: grow the template.
  for (const auto& u : named_units())
    if (u.meters < 1.0 && fits(diameter / u.meters, extent, spacing)) return {1.0 / u.meters, UnitSource::Size, std::string("m->") + u.name};
  INFERMOD_CHECK(false, "template " << name << " is " << diameter << " across and the cloud " << extent << " (point spacing " << spacing
                            << "): no common unit makes it fit; state its units (--units " << name << "=mm, or a factor)");
}

std::string describe_template_units(const std::string& name, const TemplateUnits& u, double diameter, double extent) {
  char buf[320];
  if (u.source == UnitSource::Same) {
    std::snprintf(buf, sizeof buf, "template %s: in the cloud's units (%.4g across)", name.c_str(), diameter);
  } else if (u.source == UnitSource::Given) {
    std::snprintf(buf, sizeof buf, "template %s: scaled by %.6g as given%s%s%s, %.4g across", name.c_str(), u.scale,
                  u.name.empty() ? "" : " (", long_name_of(u.name).c_str(), u.name.empty() ? "" : ")", diameter * u.scale);
  } else {
    const bool grow = u.name.rfind("m->", 0) == 0;
    const std::string unit = grow ? u.name.substr(3) : u.name;
    std::snprintf(buf, sizeof buf, "template %s: %.4g across is %.3gx the cloud's extent; %s (x %.6g), %.4g across; state --units to override",
                  name.c_str(), diameter, diameter / extent,
                  (grow ? "the cloud read as " + long_name_of(unit) + ", the template as meters" : "read as " + long_name_of(unit)).c_str(),
                  u.scale, diameter * u.scale);
  }
  return buf;
}

}  // namespace infermod
