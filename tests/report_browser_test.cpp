// The bundled clip's report (--gt --video) opened in a real browser, headless Chromium (Debian's
// `chromium`, scripts/install-deps.sh): the page loads with no console message, every image
// decodes (naturalWidth > 0), the overlay video reports its duration, and a screenshot's layout
// matches tests/golden/report_layout.png within a tolerance. Skipped, with the reason, only when
// no chromium is installed.
//
// The checks run in a copy of the page with one script appended (the report itself has none);
// the script writes its findings into the DOM, which --dump-dom prints once the page is idle.
// Regenerate the layout golden after an intended change to the page:
//   AW_UPDATE_GOLDEN=1 ctest --preset release -R ReportBrowser
// (then look at tests/golden/report_layout.png and the screenshot beside it in the build
// folder, build/release/tests/report-browser/screenshot.png, before committing).
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/common/fs_util.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using aw::test::ShellQuote;

std::string FindChromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

std::string ShellOut(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

// Chromium headless with a fresh profile and nothing that reaches the network; `args` add the
// action (--dump-dom, --screenshot=...). Returns stdout; stderr goes to `log`.
std::string Chromium(const std::string& exe, const std::string& profile, const std::string& args,
                     const std::string& url, const std::string& log) {
  const std::string cmd =
      "timeout 180 " + ShellQuote(exe) +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --user-data-dir=" +
      ShellQuote(profile) + " " + args + " " + ShellQuote(url) + " 2>" + ShellQuote(log);
  return ShellOut(cmd);
}

// The screenshot's layout: grey, reduced 8x by area averaging (text becomes grey bands, pictures
// blocks): what moves when a section grows, shrinks or is missing, not a pixel's anti-aliasing.
cv::Mat Layout(const cv::Mat& bgr) {
  cv::Mat gray, small;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::resize(gray, small, cv::Size(bgr.cols / 8, bgr.rows / 8), 0, 0, cv::INTER_AREA);
  return small;
}

TEST(ReportBrowser, BundledClipReportLoadsDecodesPlaysAndKeepsItsLayout) {
  const std::string chromium = FindChromium();
  if (chromium.empty()) GTEST_SKIP() << "no chromium installed (scripts/install-deps.sh adds it)";
  ::unsetenv("DISPLAY");
  aw::test::TempDir dir("report-browser");
  const std::string clip = aw::test::SourceDir() + "/assets/clips/default/clip.mp4";
  const std::string out = dir / "report";
  const auto r = aw::test::RunAerowatch(
      "report " + ShellQuote(clip) + " --out " + ShellQuote(out) + " --gt " +
      ShellQuote(aw::test::SourceDir() + "/assets/clips/default") + " --video");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = aw::ReadFileText(out + "/index.html");

  // 1. The page itself: no console message at all (it has no script; any message is the
  //    browser's complaint about the page, e.g. a blocked or broken resource).
  fs::create_directories(dir / "profile1");
  Chromium(chromium, dir / "profile1",
           "--enable-logging=stderr --v=0 --virtual-time-budget=10000 --dump-dom",
           "file://" + out + "/index.html", dir / "log1.txt");
  const std::string log1 = aw::ReadFileText(dir / "log1.txt");
  std::string console;
  for (size_t at = log1.find(":CONSOLE"); at != std::string::npos;
       at = log1.find(":CONSOLE", at + 1))
    console += log1.substr(at, log1.find('\n', at) - at) + "\n";
  EXPECT_TRUE(console.empty()) << console;

  // 2. Images and video, from a copy of the page with a checking script.
  const std::string script =
      "<script>window.addEventListener('load',function(){"
      "var im=document.images,bad=[];"
      "for(var i=0;i<im.length;i++)if(!(im[i].complete&&im[i].naturalWidth>0))bad.push(im[i].alt);"
      "var v=document.querySelector('video');"
      "function done(){var p=document.createElement('pre');p.id='aw-check';"
      "p.textContent='AWCHECK images='+im.length+' bad=['+bad.join(',')+'] duration='+"
      "(v?v.duration:-1)+' error='+(v&&v.error?v.error.code:0)+' END';"
      "document.body.appendChild(p);}"
      "if(v&&v.readyState<1){v.addEventListener('loadedmetadata',done);"
      "v.addEventListener('error',done);}else done();});</script>";
  std::string checked = html;
  const size_t body_end = checked.rfind("</body>");
  ASSERT_NE(body_end, std::string::npos);
  checked.insert(body_end, script);
  aw::WriteFileAtomic(out + "/check.html", checked);
  fs::create_directories(dir / "profile2");
  const std::string dom =
      Chromium(chromium, dir / "profile2", "--virtual-time-budget=15000 --dump-dom",
               "file://" + out + "/check.html", dir / "log2.txt");
  // The checking script's line: AWCHECK images=N bad=[LIST] duration=D error=E END, the
  // occurrence with a number (the script's own source in the DOM has the marker too).
  const std::string marker = "AWCHECK images=";
  size_t line_at = dom.find(marker);
  while (line_at != std::string::npos &&
         (line_at + marker.size() >= dom.size() ||
          std::isdigit(static_cast<unsigned char>(dom[line_at + marker.size()])) == 0))
    line_at = dom.find(marker, line_at + 1);
  ASSERT_NE(line_at, std::string::npos) << "the checking script did not report; chromium log:\n"
                                        << aw::ReadFileText(dir / "log2.txt").substr(0, 2000);
  const std::string line = dom.substr(line_at, dom.find(" END", line_at) - line_at);
  const auto field = [&line](const std::string& key, const std::string& end) {
    const size_t from = line.find(key);
    if (from == std::string::npos) return std::string("?");
    const size_t at = from + key.size();
    return line.substr(at, line.find(end, at) - at);
  };
  const std::string images = field("images=", " "), bad = field("bad=[", "]"),
                    duration_text = field("duration=", " "), error = field("error=", " ");
  size_t img_tags = 0;
  for (size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1))
    ++img_tags;
  EXPECT_EQ(images, std::to_string(img_tags));
  EXPECT_GT(img_tags, 5u);
  EXPECT_EQ(bad, "") << "images that did not decode";
  EXPECT_EQ(error, "0") << "the video element reports a media error";
  const double duration = std::atof(duration_text.c_str());
  EXPECT_NEAR(duration, 10.0, 0.2) << "300 frames at 30 fps: " << duration_text;

  // 3. The layout of the top of the page against the golden one; the video keeps its box but
  //    is not painted (whether its first frame is decoded by then is a matter of timing).
  std::string still = html;
  const size_t head_end = still.find("</head>");
  ASSERT_NE(head_end, std::string::npos);
  still.insert(head_end, "<style>video{visibility:hidden}</style>");
  aw::WriteFileAtomic(out + "/layout.html", still);
  fs::create_directories(dir / "profile3");
  const std::string shot = dir / "screenshot.png";
  Chromium(chromium, dir / "profile3",
           "--hide-scrollbars --window-size=1280,2400 --virtual-time-budget=10000 --screenshot=" +
               ShellQuote(shot),
           "file://" + out + "/layout.html", dir / "log3.txt");
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << "no screenshot; chromium log:\n"
                            << aw::ReadFileText(dir / "log3.txt").substr(0, 2000);
  ASSERT_EQ(img.size(), cv::Size(1280, 2400));
  const std::string keep = fs::read_symlink("/proc/self/exe").parent_path().string() +
                           "/report-browser";  // beside this test's executable
  fs::create_directories(keep);
  cv::imwrite(keep + "/screenshot.png", img);  // for CI to archive and for a look
  const cv::Mat layout = Layout(img);
  const std::string golden = aw::test::TestDataDir() + "/golden/report_layout.png";
  if (std::getenv("AW_UPDATE_GOLDEN") != nullptr) {
    ASSERT_TRUE(cv::imwrite(golden, layout));
    GTEST_SKIP() << "wrote " << golden;
  }
  const cv::Mat want = cv::imread(golden, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(want.empty()) << golden << " missing: run with AW_UPDATE_GOLDEN=1 once";
  ASSERT_EQ(want.size(), layout.size());
  cv::Mat diff;
  cv::absdiff(want, layout, diff);
  // A section moved by a line of text shifts every band below it: far beyond these.
  EXPECT_LE(cv::mean(diff)[0], 4.0);
  EXPECT_LT(cv::countNonZero(diff > 40), static_cast<int>(0.02 * diff.total()));
}

}  // namespace
