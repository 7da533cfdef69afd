#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gesture_csv.hpp"
#include "recording_preparation.hpp"

using namespace marionette::recognizer;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(RecognizerGestureCsv, AButtonColumnIsTheGestureButtonWithItsPressAndRelease) {
  // Two recordings: one whose button goes down at 0.02 s and up at 0.05 s, one held from its
  // first row to its last.
  const auto path = write_temp("marionette-button.csv",
                               "user,gesture,repetition,t,ax_g,ay_g,az_g,button\n"
                               "1,a,1,0.00,0,0,1,0\n1,a,1,0.01,0,0,1,0\n1,a,1,0.02,0,0,1,1\n"
                               "1,a,1,0.03,0,0,1,1\n1,a,1,0.04,0,0,1,1\n1,a,1,0.05,0,0,1,0\n"
                               "1,b,1,0.00,0,0,1,1\n1,b,1,0.01,0,0,1,1\n");
  const auto file = read_labelled_csv(path);
  ASSERT_TRUE(file.has_button);
  ASSERT_EQ(file.recordings.size(), 2u);
  const auto& a = file.recordings[0].frames;
  EXPECT_EQ(a[1].buttons, 0u);
  EXPECT_EQ(a[2].pressed, MAR_BUTTON_GESTURE);
  EXPECT_EQ(a[3].pressed, 0u);
  EXPECT_EQ(a[4].buttons, MAR_BUTTON_GESTURE);
  EXPECT_EQ(a[5].released, MAR_BUTTON_GESTURE);
  EXPECT_EQ(file.recordings[1].frames[0].pressed, MAR_BUTTON_GESTURE);
  EXPECT_EQ(file.channels, (std::vector<std::string>{"ax_g", "ay_g", "az_g"}));  // not a channel
  // The segmenter cuts the first at the press and the release, with no padding.
  const auto g = gesture_frames(a, {});
  ASSERT_EQ(g.size(), 4u);
  EXPECT_DOUBLE_EQ(g.front().t, 0.02);
  EXPECT_DOUBLE_EQ(g.back().t, 0.05);

  const auto bad = write_temp("marionette-bad-button.csv",
                              "user,gesture,repetition,t,ax,ay,az,button\n"
                              "1,a,1,0.00,0,0,1,down\n");
  try {
    read_labelled_csv(bad);
    FAIL() << "a button that is not a number was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), bad + ":2: button is not a number: \"down\"");
  }
}

TEST(RecognizerGestureCsv, WhatIsWrittenReadsBackTheSame) {
  const auto path = write_temp("marionette-roundtrip.csv",
                               "split,user,session,gesture,repetition,t,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,"
                               "mx_ut,my_ut,mz_ut,pressure,button\n"
                               "train,1,2,up,1,0.00,0,0.5,1,90,0,0,20,0,-40,1013.25,0\n"
                               "train,1,2,up,1,0.01,0.25,0.5,1,0,-90,0,20,0,-40,1013.5,1\n"
                               "test,1,2,down,3,0.00,0,0,-1,0,0,180,21,1,-41,1012,1\n");
  const auto file = read_labelled_csv(path);
  std::ostringstream out;
  write_labelled_csv(out, file);
  const auto again = read_labelled_csv(write_temp("marionette-roundtrip-2.csv", out.str()));
  ASSERT_EQ(again.recordings.size(), file.recordings.size());
  EXPECT_EQ(again.extra_names, std::vector<std::string>{"pressure"});
  EXPECT_TRUE(again.has_button);
  for (std::size_t r = 0; r < file.recordings.size(); ++r) {
    EXPECT_EQ(again.recordings[r].keys, file.recordings[r].keys);
    ASSERT_EQ(again.recordings[r].frames.size(), file.recordings[r].frames.size());
    for (std::size_t i = 0; i < file.recordings[r].frames.size(); ++i) {
      const auto &x = file.recordings[r].frames[i], &y = again.recordings[r].frames[i];
      EXPECT_DOUBLE_EQ(x.t, y.t);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(x.accel[k], y.accel[k], 1e-7);
        EXPECT_NEAR(x.gyro[k], y.gyro[k], 1e-7);
        EXPECT_NEAR(x.mag[k], y.mag[k], 1e-7);
      }
      EXPECT_EQ(x.extra, y.extra);
      EXPECT_EQ(x.buttons, y.buttons);
      EXPECT_EQ(x.pressed, y.pressed);
    }
  }
}
