// Tests of planning/toolpath_io.hpp: JSON round trip and errors, CSV header and scan-frame columns.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "toothprep/planning/toolpath_io.hpp"

namespace {

using namespace toothprep;


Toolpath<double> sample_path() {
  Toolpath<double> tp;
  tp.tooth = ToothKind::premolar;
  tp.cutter = parse_cutter_spec("bull:d=1.2,rc=0.2,l=5");
  tp.X_ST = Eigen::Translation3d(1.5, -2.25, 10.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  tp.safe_point_T = {0.1, 0.2, 15.0};
  const Segment segs[] = {Segment::entry, Segment::prefinishing, Segment::axial, Segment::transition,
                          Segment::occlusal, Segment::exit, Segment::link};
  for (int i = 0; i < 14; ++i) {
    ToolpathPoint<double> q;
    q.p_T = {std::cos(i * 0.7) * 3.0, std::sin(i * 0.7) * 2.0, 0.1 * i + 1.0 / 3.0};
    q.yaw_T = i % 2 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d::Zero();
    q.segment = segs[i % 7];
    q.layer = i - 2;
    q.contact = i % 3 == 0;
    tp.points.push_back(q);
  }
  assign_feeds(tp, FeedOptions<double>{});
  tp.protection_points = {{3, 0.0125, ProtectionCause::neighbour}, {9, 1e-7, ProtectionCause::footprint}};
  return tp;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("toothprep_planning_" + name)).string();
}

TEST(ToolpathJson, RoundTripIsExact) {
  const auto tp = sample_path();
  const std::string path = temp_path("round_trip.json");
  write_toolpath_json(path, tp);
  const auto back = read_toolpath_json(path);
  EXPECT_EQ(back.tooth, tp.tooth);
  EXPECT_EQ(back.cutter.kind, tp.cutter.kind);
  EXPECT_EQ(back.cutter.radius_mm, tp.cutter.radius_mm);
  EXPECT_EQ(back.cutter.corner_radius_mm, tp.cutter.corner_radius_mm);
  EXPECT_EQ(back.cutter.flute_length_mm, tp.cutter.flute_length_mm);
  EXPECT_EQ(back.X_ST.matrix(), tp.X_ST.matrix());
  EXPECT_EQ(back.safe_point_T, tp.safe_point_T);
  ASSERT_EQ(back.points.size(), tp.points.size());
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    EXPECT_EQ(back.points[i].p_T, tp.points[i].p_T) << i;
    EXPECT_EQ(back.points[i].yaw_T, tp.points[i].yaw_T) << i;
    EXPECT_EQ(back.points[i].segment, tp.points[i].segment) << i;
    EXPECT_EQ(back.points[i].feed_mm_s, tp.points[i].feed_mm_s) << i;
    EXPECT_EQ(back.points[i].time_s, tp.points[i].time_s) << i;
    EXPECT_EQ(back.points[i].layer, tp.points[i].layer) << i;
    EXPECT_EQ(back.points[i].contact, tp.points[i].contact) << i;
  }
  ASSERT_EQ(back.protection_points.size(), 2u);
  EXPECT_EQ(back.protection_points[1].index, 9u);
  EXPECT_EQ(back.protection_points[1].penetration_mm, 1e-7);
  EXPECT_EQ(back.protection_points[0].cause, ProtectionCause::neighbour);
  EXPECT_EQ(back.protection_points[1].cause, ProtectionCause::footprint);
  // The document carries its schema tag, version, units, frame and stage summaries.
  const auto j = toolpath_to_json(tp);
  EXPECT_EQ(j["format"], "toothprep.toolpath");
  EXPECT_EQ(j["version"], 2);
  EXPECT_EQ(j["units"]["length"], "mm");
  EXPECT_EQ(j["frame"], "tooth");
  EXPECT_EQ(j["stages"].size(), 7u);
  EXPECT_NEAR(j["total_time_s"].get<double>(), tp.total_time_s(), 0);
  std::remove(path.c_str());
}

void expect_io_error(const nlohmann::json& j, const std::string& needle) {
  try {
    (void)toolpath_from_json(j, "case.json");
    ADD_FAILURE() << "no IoError for " << needle;
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("case.json"), std::string::npos) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << m;
  }
}

TEST(ToolpathJson, MalformedDocumentsNameTheFileAndTheProblem) {
  const auto good = toolpath_to_json(sample_path());
  auto j = good;
  j["format"] = "other";
  expect_io_error(j, "format");
  j = good;
  j["version"] = 99;
  expect_io_error(j, "version");
  j = good;
  j.erase("cutter");
  expect_io_error(j, "cutter");
  j = good;
  j["points"][2][6] = "drilling";
  expect_io_error(j, "points[2]");
  j = good;
  j["points"][4].erase(j["points"][4].begin());
  expect_io_error(j, "points[4]");
  j = good;
  j["protection_points"][0]["index"] = 1000;
  expect_io_error(j, "protection_points[0]");
  j = good;
  j["protection_points"][1]["cause"] = "bad luck";
  expect_io_error(j, "protection_points[1]: cause");
  j = good;
  j["X_ST"][0][0] = 2.0;
  expect_io_error(j, "X_ST");
  j = good;
  j["tooth"] = "wisdom";
  expect_io_error(j, "wisdom");
  // Not JSON at all: the file name and a byte position.
  const std::string path = temp_path("broken.json");
  { std::ofstream(path) << "{\"format\": \"toothprep.toolpath\", "; }
  try {
    (void)read_toolpath_json(path);
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos);
  }
  std::remove(path.c_str());
  EXPECT_THROW((void)read_toolpath_json(temp_path("does_not_exist.json")), IoError);
}

// A version-1 document (protection points without a cause) reads with cause "footprint".
TEST(ToolpathJson, VersionOneReadsWithFootprintCauses) {
  auto j = toolpath_to_json(sample_path());
  j["version"] = 1;
  for (auto& p : j["protection_points"]) p.erase("cause");
  const auto back = toolpath_from_json(j, "v1.json");
  ASSERT_EQ(back.protection_points.size(), 2u);
  EXPECT_EQ(back.protection_points[0].cause, ProtectionCause::footprint);
  EXPECT_EQ(back.protection_points[0].penetration_mm, 0.0125);
}

TEST(ToolpathCsv, ExactHeaderScanFrameColumnsAndReadBack) {
  const auto tp = sample_path();
  const std::string text = toolpath_csv(tp);
  EXPECT_EQ(text.substr(0, text.find('\n')), "index,segment,x,y,z,axis_x,axis_y,axis_z,yaw_x,yaw_y,yaw_z,feed_mm_s,time_s");
  const std::string path = temp_path("path.csv");
  write_toolpath_csv(path, tp);
  const auto rows = read_toolpath_csv(path);
  ASSERT_EQ(rows.size(), tp.points.size());
  const Eigen::Vector3d axis = tp.X_ST.linear().col(2);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].index, i);
    EXPECT_EQ(rows[i].segment, tp.points[i].segment);
    EXPECT_EQ(rows[i].p_S, tp.X_ST * tp.points[i].p_T);        // 17 digits: exact
    EXPECT_EQ(rows[i].axis_S, axis);
    EXPECT_NEAR(rows[i].axis_S.norm(), 1.0, 1e-15);
    EXPECT_EQ(rows[i].yaw_S, Eigen::Vector3d(tp.X_ST.linear() * tp.points[i].yaw_T));
    EXPECT_EQ(rows[i].feed_mm_s, tp.points[i].feed_mm_s);
    EXPECT_EQ(rows[i].time_s, tp.points[i].time_s);
  }
  std::remove(path.c_str());
  EXPECT_THROW(parse_toolpath_csv("index,segment,x\n", "a.csv"), IoError);
  const std::string hdr(kToolpathCsvHeader);
  EXPECT_THROW(parse_toolpath_csv(hdr + "\n0,axial,1,2,3,0,0,1,0,0,0,1.4\n", "b.csv"), IoError);
  EXPECT_THROW(parse_toolpath_csv(hdr + "\n0,milling,1,2,3,0,0,1,0,0,0,1.4,0\n", "c.csv"), IoError);
  EXPECT_THROW(parse_toolpath_csv(hdr + "\n0,axial,1,x,3,0,0,1,0,0,0,1.4,0\n", "d.csv"), IoError);
  try {
    (void)parse_toolpath_csv(hdr + "\n0,axial,1,2,3,0,0,1,0,0,0,1.4,0\n2,axial,1,2,3,0,0,1,0,0,0,1.4,0\n", "e.csv");
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("e.csv' line 3"), std::string::npos) << e.what();
  }
}

}  // namespace
