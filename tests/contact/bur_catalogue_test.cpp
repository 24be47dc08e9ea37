// The bur catalogue: every shipped entry is a valid cutter whose largest radius is its ISO size, every
// way a clinician writes a code resolves to the same cutter, and bad codes list the valid choices.
#include "toothprep/contact/bur_catalogue.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "toothprep/contact/cutters.hpp"

namespace toothprep {
namespace {

const BurCatalogue& shipped() {
  static const BurCatalogue cat = read_bur_catalogue(std::string(TOOTHPREP_TEST_DATA) + "/../../data/burs.json");
  return cat;
}

void expect_same(const CutterSpec& a, const CutterSpec& b, const std::string& what) {
  EXPECT_EQ(a.kind, b.kind) << what;
  EXPECT_DOUBLE_EQ(a.radius_mm, b.radius_mm) << what;
  EXPECT_DOUBLE_EQ(a.flute_length_mm, b.flute_length_mm) << what;
  EXPECT_DOUBLE_EQ(a.corner_radius_mm, b.corner_radius_mm) << what;
  EXPECT_DOUBLE_EQ(a.half_angle_rad, b.half_angle_rad) << what;
}

TEST(BurCatalogue, EveryEntryIsAValidCutterWhoseLargestDiameterIsItsIsoSize) {
  const auto& cat = shipped();
  ASSERT_GE(cat.shapes.size(), 10u);
  std::size_t n = 0;
  for (const auto& s : cat.shapes)
    for (const auto& z : s.sizes) {
      const std::string code = s.figure + "-" + z;
      const Bur b = resolve_bur(cat, code);
      EXPECT_EQ(b.code, code);
      EXPECT_EQ(b.spec.kind, s.kind) << code;
      const double D = std::stoi(z) / 10.0;
      visit_cutter(b.spec, [&](const auto& c) {
        // The ISO size is the largest diameter of the working part: the radius at the top of the flute.
        EXPECT_NEAR(2 * c.max_radius(), D, 1e-12) << code;
        EXPECT_NEAR(c.flute_length(), s.working_length_mm ? *s.working_length_mm : D / 2, 1e-12) << code;
        // Radii grow (or stay) from the tip up: a valid, convex bur.
        EXPECT_LE(c.radius_at_height(0.0), c.radius_at_height(c.flute_length())) << code;
        return 0;
      });
      ++n;
    }
  EXPECT_EQ(n + cat.aliases.size(), bur_codes(cat).size());
}

TEST(BurCatalogue, RoundEndTaperDimensionsByHand) {
  // 856-016: D = 1.6 mm at L = 8 mm, half angle 2°. Tip sphere rb = (0.8 − 8 tan 2°) cos 2° / (1 − sin 2°).
  const Bur b = resolve_bur(shipped(), "856-016");
  const double a = 2.0 * 3.14159265358979323846 / 180.0;
  const double rb = (0.8 - 8.0 * std::tan(a)) * std::cos(a) / (1 - std::sin(a));
  EXPECT_EQ(b.spec.kind, CutterKind::taper_round);
  EXPECT_NEAR(b.spec.corner_radius_mm, rb, 1e-12);
  EXPECT_NEAR(rb, 0.539, 5e-4);
  EXPECT_NEAR(b.spec.half_angle_rad, a, 1e-15);
  EXPECT_EQ(b.label, "856-016 round-end taper (round-end taper Ø1.60 mm at the top (tip radius 0.54 mm, 2.0° half angle), 8.0 mm long)");
  // 847-014 flat-end taper: tip Ø = 1.4 − 2·8·tan 2°.
  const Bur t = resolve_bur(shipped(), "847-014");
  EXPECT_NEAR(2 * t.spec.radius_mm, 1.4 - 16 * std::tan(a), 1e-12);
}

TEST(BurCatalogue, EveryWayOfWritingACodeGivesTheSameBur) {
  const auto& cat = shipped();
  const CutterSpec ref = resolve_bur(cat, "856-016").spec;
  for (const char* code : {"856-016", "856.016", "856/016", "856 016", "856.314.016", "6856-016", "6856.314.016", "5856-016", "8856-016",
                           "G856-016", "F856-016", "SF856-016", "856XC-016", "806 314 198 524 016", "round-end-taper-016",
                           "Round-End Taper 016"}) {
    SCOPED_TRACE(code);
    const Bur b = resolve_bur(cat, code);
    expect_same(b.spec, ref, code);
    EXPECT_EQ(b.code, "856-016");
  }
  // A name that is unique picks its figure; the exact name wins over longer ones that start with it.
  EXPECT_EQ(resolve_bur(cat, "flat-end-cylinder-012").code, "836-012");
  EXPECT_EQ(resolve_bur(cat, "round-end-cylinder-long-014").code, "882-014");
  EXPECT_EQ(resolve_bur(cat, "round-012").code, "801-012");
}

TEST(BurCatalogue, AliasesAndExplicitDescriptions) {
  const auto& cat = shipped();
  const Bur sf = resolve_bur(cat, "SF-10");
  EXPECT_EQ(sf.spec.kind, CutterKind::flat);
  EXPECT_DOUBLE_EQ(sf.spec.radius_mm, 0.5);
  EXPECT_DOUBLE_EQ(sf.spec.flute_length_mm, 4.0);
  EXPECT_EQ(resolve_bur(cat, "sf-10").code, "SF-10");
  const Bur e = resolve_bur(cat, "ball:d=1.2,l=5");
  EXPECT_EQ(e.spec.kind, CutterKind::ball);
  EXPECT_DOUBLE_EQ(e.spec.radius_mm, 0.6);
  EXPECT_EQ(e.label, "ball-end cylinder Ø1.20 mm, 5.0 mm long");
  EXPECT_EQ(describe_cutter(parse_cutter_spec("flat:d=1.0,l=4.0")), "flat-end cylinder Ø1.00 mm, 4.0 mm long");
}

TEST(BurCatalogue, BadCodesNameTheValidChoices) {
  const auto& cat = shipped();
  auto message = [&](const char* code) {
    try {
      resolve_bur(cat, code);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // A shape the catalogue lacks: every shape with its sizes is listed, and how to describe a bur.
  const std::string m = message("847KR-016");
  EXPECT_NE(m.find("bur '847KR-016'"), std::string::npos) << m;
  EXPECT_NE(m.find("856 round-end taper (012, 014, 016, 018, 021)"), std::string::npos) << m;
  EXPECT_NE(m.find("SF-10"), std::string::npos) << m;
  EXPECT_NE(m.find("flat:d=1.0,l=4.0"), std::string::npos) << m;
  // A size the shape does not come in.
  const std::string s = message("856-030");
  EXPECT_NE(s.find("comes in sizes 012, 014, 016, 018, 021"), std::string::npos) << s;
  // A name that fits several shapes lists them.
  const std::string n = message("flat-end-014");
  EXPECT_NE(n.find("could be"), std::string::npos) << n;
  EXPECT_NE(n.find("836"), std::string::npos) << n;
  EXPECT_NE(n.find("847"), std::string::npos) << n;
  EXPECT_NE(message("wisdom").find("not a catalogue code"), std::string::npos);
  // A broken description is still parse_cutter_spec's error.
  EXPECT_NE(message("flat:d=-1").find("dimensions out of range"), std::string::npos);
}

TEST(BurCatalogue, MalformedCataloguesAreRefusedNamingTheFile) {
  auto message = [](const std::string& text) {
    try {
      parse_bur_catalogue(text, "burs.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("[1, 2]").find("burs.json: not a JSON object"), std::string::npos);
  EXPECT_NE(message(R"({"format": "other", "format_version": 1, "shapes": []})").find("\"format\" is not"), std::string::npos);
  EXPECT_NE(message(R"({"format": "toothprep-bur-catalogue", "format_version": 9, "shapes": []})").find("unsupported \"format_version\" 9"),
            std::string::npos);
  EXPECT_NE(message(R"({"format": "toothprep-bur-catalogue", "format_version": 1, "shapes": [{"figure": "1", "name": "x", "kind": "drill", "sizes": ["010"]}]})")
                .find("unknown kind 'drill'"),
            std::string::npos);
  EXPECT_NE(message(R"({"format": "toothprep-bur-catalogue", "format_version": 1, "shapes": [{"figure": "1", "name": "x", "kind": "flat"}]})")
                .find("shape \"1\""),
            std::string::npos);
  EXPECT_THROW(read_bur_catalogue("/nonexistent/burs.json"), IoError);
}

}  // namespace
}  // namespace toothprep

namespace toothprep {
namespace {
TEST(BurCatalogue, EveryShapeIsDocumentedInTheCliReference) {
  std::ifstream f(std::string(TOOTHPREP_TEST_DATA) + "/../../docs/cli.md");
  const std::string doc((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(doc.empty());
  for (const auto& s : shipped().shapes) EXPECT_NE(doc.find(s.figure), std::string::npos) << s.figure << " " << s.name;
  for (const auto& a : shipped().aliases) EXPECT_NE(doc.find(a.code), std::string::npos) << a.code;
}
}  // namespace
}  // namespace toothprep
