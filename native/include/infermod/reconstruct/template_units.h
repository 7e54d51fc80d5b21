#pragma once
// Templates in other units than the cloud (a CAD model or a scan in millimeters beside a scene in
// meters): the factor that brings a template file into the cloud's units, given by the user or
// read off the template's size against the cloud's.
#include <string>

namespace infermod {

/// How a template's unit factor was decided.
enum class UnitSource {
  Given,  ///< the user stated the units or the factor
  Same,   ///< automatic: the template's size fits the cloud as it is
  Size,   ///< automatic: the template's size fits the cloud only after this factor
};

struct TemplateUnits {
  double scale = 1.0;  ///< template file coordinates x scale = cloud coordinates
  UnitSource source = UnitSource::Same;
  std::string name;    ///< the unit the factor stands for ("mm", "cm", ...; "" for a bare number)
};

/// The factor from a unit to meters, or a positive number as a factor: "m" 1, "dm" 0.1,
/// "cm" 0.01, "mm" 0.001, "in" 0.0254, "ft" 0.3048, "0.001" 0.001. "auto" is not a unit here.
/// Throws Error for anything else, naming the accepted spellings.
TemplateUnits parse_template_units(const std::string& text);

/// The factor that makes a template of the given diameter a plausible object of a cloud with
/// this extent (bounding-box diagonal) and point spacing: 1 when the template fits as it is
/// (no larger than kMaxTemplateToExtent times the extent, and spanning at least
/// kMinTemplateSpacings spacings); else the first common unit, millimeters first (the unit of
/// most CAD models and object scans), whose factor makes it fit. Throws Error naming the sizes
/// when no unit does.
TemplateUnits template_units_from_size(const std::string& name, double template_diameter, double cloud_extent,
                                       double cloud_spacing);

/// One line for the report: "template parasaurolophus: 304.2 across, 268x the cloud; read as
/// millimeters (x 0.001), 0.304 across".
std::string describe_template_units(const std::string& name, const TemplateUnits& units, double template_diameter,
                                    double cloud_extent);

/// A template as large as this many cloud extents cannot be in the cloud.
constexpr double kMaxTemplateToExtent = 2.0;
/// A template spanning fewer point spacings than this leaves too few points to recognize.
constexpr double kMinTemplateSpacings = 5.0;

}  // namespace infermod
