// Template units (reconstruct/template_units.h): stated units parse to their factors, and a
// template's size against the cloud's picks the unit a user would have meant, or says that none
// fits.
#include <gtest/gtest.h>

#include "../test_helpers.h"
#include "infermod/base/error.h"
#include "infermod/reconstruct/template_units.h"

namespace infermod {
namespace {

using test::error_message;
using test::mentions;

TEST(TemplateUnits, StatedUnitsAndFactorsParse) {
  EXPECT_DOUBLE_EQ(parse_template_units("mm").scale, 0.001);
  EXPECT_DOUBLE_EQ(parse_template_units("cm").scale, 0.01);
  EXPECT_DOUBLE_EQ(parse_template_units("in").scale, 0.0254);
  EXPECT_DOUBLE_EQ(parse_template_units("ft").scale, 0.3048);
  EXPECT_DOUBLE_EQ(parse_template_units("m").scale, 1.0);
  EXPECT_DOUBLE_EQ(parse_template_units("2.5").scale, 2.5);
  EXPECT_EQ(parse_template_units("mm").source, UnitSource::Given);
  for (const char* bad : {"furlong", "-1", "0", "", "1e999", "mm2", "nan"})
    EXPECT_TRUE(mentions(error_message([&] { parse_template_units(bad); }), "expected m, dm, cm, mm, in, ft or a positive factor"))
        << bad;
}

TEST(TemplateUnits, AFittingTemplateIsLeftAsItIs) {
  // a 20 cm object in a 1 m scene sampled every 5 mm
  const TemplateUnits u = template_units_from_size("box", 0.2, 1.0, 0.005);
  EXPECT_EQ(u.source, UnitSource::Same);
  EXPECT_EQ(u.scale, 1.0);
  // as large as the scene, or a little larger (a partial view of it), still fits
  EXPECT_EQ(template_units_from_size("box", 1.9, 1.0, 0.005).scale, 1.0);
}

TEST(TemplateUnits, SizeGivesTheUnitAUserMeant) {
  // the same object in millimeters: 200 across
  TemplateUnits u = template_units_from_size("box", 200, 1.0, 0.005);
  EXPECT_EQ(u.source, UnitSource::Size);
  EXPECT_DOUBLE_EQ(u.scale, 0.001);
  EXPECT_EQ(u.name, "mm");
  EXPECT_TRUE(mentions(describe_template_units("box", u, 200, 1.0), "read as millimeters (x 0.001)"));
  // 20 across: as millimeters it would span 4 spacings, too few to be an object; as centimeters it fits
  u = template_units_from_size("box", 20, 1.0, 0.005);
  EXPECT_DOUBLE_EQ(u.scale, 0.01);
  // a template in meters beside a cloud in millimeters
  u = template_units_from_size("box", 0.2, 1000.0, 5.0);
  EXPECT_DOUBLE_EQ(u.scale, 1000.0);
  EXPECT_TRUE(mentions(describe_template_units("box", u, 0.2, 1000.0), "the cloud read as millimeters"));
}

TEST(TemplateUnits, NoFittingUnitIsAnErrorNamingTheSizes) {
  const std::string e = error_message([] { template_units_from_size("tower", 1e9, 1.0, 0.005); });
  EXPECT_TRUE(mentions(e, "template tower is 1e+09 across and the cloud 1")) << e;
  EXPECT_TRUE(mentions(e, "--units tower=mm")) << e;
  EXPECT_TRUE(mentions(error_message([] { template_units_from_size("dot", 0.0, 1.0, 0.005); }), "has no size")) ;
  EXPECT_TRUE(mentions(error_message([] { template_units_from_size("box", 0.2, 0.0, 0.0); }), "the cloud has no extent"));
}

}  // namespace
}  // namespace infermod
