// The ffmpeg pipe on synthetic frames: H.264 of the right size and count, rows the right way up,
// clear errors, and no half-written file when ffmpeg fails.
#include "legi/media/ffmpeg_writer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "legi/common/error.h"
#include "media_test_util.h"

namespace legi::media {
namespace {

using test::Exists;

// a frame whose top half is red and bottom half blue, in OpenGL's bottom-first row order
std::vector<uint8_t> TopRedBottomBlue(int w, int h) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  for (int r = 0; r < h; ++r) {  // r = 0: the bottom row
    for (int u = 0; u < w; ++u) {
      uint8_t* p = rgb.data() + (static_cast<size_t>(r) * w + u) * 3;
      const bool top = r >= h / 2;
      p[0] = top ? 220 : 20;
      p[1] = 20;
      p[2] = top ? 20 : 220;
    }
  }
  return rgb;
}

TEST(FfmpegWriter, WritesH264WithRowsTheRightWayUp) {
  const std::string dir = test::OutDir("writer");
  const std::string file = dir + "/synthetic.mp4";
  const int w = 64, h = 48;
  {
    FfmpegWriter writer(file, w, h, 30);
    const auto frame = TopRedBottomBlue(w, h);
    for (int i = 0; i < 12; ++i) ASSERT_TRUE(writer.Write(frame.data()));
    EXPECT_FALSE(Exists(file));  // only the temporary file until Finish
    EXPECT_TRUE(Exists(file + ".part"));
    writer.Finish();
    EXPECT_EQ(writer.frames(), 12);
  }
  ASSERT_TRUE(Exists(file));
  EXPECT_FALSE(Exists(file + ".part"));
  const std::string probe = test::Probe(file);
  EXPECT_EQ(test::ProbeField(probe, "codec_name"), "h264") << probe;
  EXPECT_EQ(test::ProbeField(probe, "width"), "64");
  EXPECT_EQ(test::ProbeField(probe, "height"), "48");
  EXPECT_EQ(test::ProbeField(probe, "pix_fmt"), "yuv420p");
  EXPECT_EQ(test::ProbeField(probe, "avg_frame_rate"), "30/1");
  EXPECT_EQ(test::ProbeField(probe, "nb_read_frames"), "12");

  // decoded top first: red above, blue below
  const auto frame = test::DecodeFrame(file, 5);
  ASSERT_EQ(frame.size(), static_cast<size_t>(w) * h * 3);
  const uint8_t* top = frame.data() + (static_cast<size_t>(4) * w + w / 2) * 3;
  const uint8_t* bottom = frame.data() + (static_cast<size_t>(h - 5) * w + w / 2) * 3;
  EXPECT_GT(top[0], 150);
  EXPECT_LT(top[2], 80);
  EXPECT_GT(bottom[2], 150);
  EXPECT_LT(bottom[0], 80);
}

TEST(FfmpegWriter, MissingProgramIsAClearError) {
  const std::string dir = test::OutDir("missing");
  EncoderOptions o;
  o.program = "/nonexistent/ffmpeg";
  try {
    FfmpegWriter writer(dir + "/v.mp4", 64, 48, 30, o);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start '/nonexistent/ffmpeg'"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(Exists(dir + "/v.mp4.part"));
  EXPECT_FALSE(Exists(dir + "/v.mp4"));
}

TEST(FfmpegWriter, FailingEncoderLeavesNoFile) {
  const std::string dir = test::OutDir("failing");
  const std::string file = dir + "/v.mp4";
  EncoderOptions o;
  o.preset = "no-such-preset";  // libx264 refuses it after ffmpeg has started
  FfmpegWriter writer(file, 64, 48, 30, o);
  const auto frame = TopRedBottomBlue(64, 48);
  for (int i = 0; i < 200 && writer.Write(frame.data()); ++i) {
  }
  try {
    writer.Finish();
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg failed writing " + file), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("exit status"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Exists(file));
  EXPECT_FALSE(Exists(file + ".part"));
}

TEST(FfmpegWriter, BadFolderOrSizeIsAnErrorAtOnce) {
  EXPECT_THROW(FfmpegWriter("/nonexistent/dir/v.mp4", 64, 48, 30), RunError);
  const std::string dir = test::OutDir("bad");
  EXPECT_THROW(FfmpegWriter(dir + "/v.mp4", 63, 48, 30), RunError);
  EXPECT_THROW(FfmpegWriter(dir + "/v.mp4", 64, 48, 0), RunError);
  EXPECT_FALSE(Exists(dir + "/v.mp4.part"));
}

TEST(FfmpegWriter, NoFrameIsAnErrorAndTheDestructorKeepsAGoodVideo) {
  const std::string dir = test::OutDir("lifecycle");
  {
    FfmpegWriter empty(dir + "/empty.mp4", 64, 48, 30);
    EXPECT_THROW(empty.Finish(), RunError);
  }
  EXPECT_FALSE(Exists(dir + "/empty.mp4"));
  EXPECT_FALSE(Exists(dir + "/empty.mp4.part"));
  {
    FfmpegWriter writer(dir + "/kept.mp4", 64, 48, 30);
    const auto frame = TopRedBottomBlue(64, 48);
    for (int i = 0; i < 3; ++i) writer.Write(frame.data());
  }  // no Finish: the destructor closes it
  EXPECT_TRUE(Exists(dir + "/kept.mp4"));
  EXPECT_EQ(test::ProbeField(test::Probe(dir + "/kept.mp4"), "nb_read_frames"), "3");
}

}  // namespace
}  // namespace legi::media
