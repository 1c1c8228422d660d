#include "ui/script.hpp"

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "ui/param_history.hpp"

namespace aw::ui {
namespace {

[[noreturn]] void Bad(const std::string& name, int line, const std::string& what) {
  throw Error(ExitCode::kUsage, name + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

}  // namespace

std::vector<ScriptCommand> ParseScript(const std::string& text, const std::string& name,
                                       const Params& initial) {
  std::vector<ScriptCommand> script;
  Params params = initial;
  ParamHistory history;  // as the App keeps it, so the lines after an undo check against it
  bool pinned = false;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> w = Words(line);
    if (w.empty() || w[0][0] == '#') continue;
    ScriptCommand c;
    c.line = n;
    const std::string& verb = w[0];
    const auto args = [&](size_t count, const char* usage) {
      if (w.size() != count + 1) Bad(name, n, "usage: " + std::string(usage));
    };
    if (verb == "set") {
      args(1, "set KEY=VALUE");
      const size_t eq = w[1].find('=');
      if (eq == std::string::npos) Bad(name, n, "usage: set KEY=VALUE");
      c.kind = ScriptCommand::Kind::kSet;
      c.key = w[1].substr(0, eq);
      const ParamInfo* info = FindParam(c.key);
      if (info == nullptr) Bad(name, n, "unknown parameter '" + c.key + "'");
      std::string error;
      if (!ParseParamValue(*info, w[1].substr(eq + 1), &c.value, &error))
        Bad(name, n, c.key + ": " + error);
      if (c.value < info->min || c.value > info->max)
        Bad(name, n,
            c.key + " = " + w[1].substr(eq + 1) + " is outside [" +
                FormatParamValue(*info, info->min) + ", " + FormatParamValue(*info, info->max) +
                "]");
      Params next = params;
      info->set(next, c.value);
      const std::vector<std::string> errors = next.Check();
      if (!errors.empty()) Bad(name, n, errors.front());
      if (info->get(next) != info->get(params)) history.Record(params, c.key);
      params = next;
    } else if (verb == "undo" || verb == "redo") {
      args(0, verb == "undo" ? "undo" : "redo");
      const bool undo = verb == "undo";
      c.kind = undo ? ScriptCommand::Kind::kUndo : ScriptCommand::Kind::kRedo;
      Params to;
      if (!(undo ? history.Undo(params, &to) : history.Redo(params, &to)))
        Bad(name, n, verb + ": no parameter change to " + verb);
      params = to;
    } else if (verb == "seek") {
      args(1, "seek FRAME (1-based)");
      char* end = nullptr;
      const long f = std::strtol(w[1].c_str(), &end, 10);
      if (end == w[1].c_str() || *end != '\0' || f < 1 || f > 1000000000)
        Bad(name, n, "seek: '" + w[1] + "' is not a frame number (1-based)");
      c.kind = ScriptCommand::Kind::kSeek;
      c.frame = static_cast<int>(f);
    } else if (verb == "wait") {
      args(0, "wait");
      c.kind = ScriptCommand::Kind::kWait;
    } else if (verb == "export") {
      args(1, "export DIR");
      c.kind = ScriptCommand::Kind::kExport;
      c.path = w[1];
    } else if (verb == "screenshot") {
      args(1, "screenshot FILE");
      c.kind = ScriptCommand::Kind::kScreenshot;
      c.path = w[1];
    } else if (verb == "pin") {
      args(0, "pin");
      c.kind = ScriptCommand::Kind::kPin;
      pinned = true;
    } else if (verb == "compare") {
      args(1, "compare FILE");
      if (!pinned) Bad(name, n, "compare: nothing pinned as A (a `pin` line first)");
      c.kind = ScriptCommand::Kind::kCompare;
      c.path = w[1];
    } else if (verb == "split") {
      args(1, "split on|off");
      if (w[1] != "on" && w[1] != "off") Bad(name, n, "split: '" + w[1] + "' is not on or off");
      if (w[1] == "on" && !pinned)
        Bad(name, n, "split on: nothing pinned as A (a `pin` line first)");
      c.kind = ScriptCommand::Kind::kSplit;
      c.value = w[1] == "on" ? 1 : 0;
    } else if (verb == "tab") {
      if (w.size() != 2 && w.size() != 3) Bad(name, n, "usage: tab NAME [SEARCH]");
      if (w[1] != "Layers" && w[1] != "Parameters" && w[1] != "Tracks" && w[1] != "Inspector" &&
          w[1] != "Sweep")
        Bad(name, n, "tab: '" + w[1] + "' is not Layers, Parameters, Tracks, Inspector or Sweep");
      c.kind = ScriptCommand::Kind::kTab;
      c.key = w[1];
      if (w.size() == 3) c.path = w[2];
    } else if (verb == "quit") {
      args(0, "quit");
      c.kind = ScriptCommand::Kind::kQuit;
    } else {
      Bad(name, n,
          "unknown command '" + verb +
              "' (set, undo, redo, seek, wait, export, screenshot, pin, compare, split, tab, "
              "quit)");
    }
    script.push_back(c);
  }
  return script;
}

void CheckScript(const std::vector<ScriptCommand>& script, const std::string& name,
                 int frame_count) {
  for (const ScriptCommand& c : script)
    if (c.kind == ScriptCommand::Kind::kSeek && c.frame > frame_count)
      Bad(name, c.line,
          "seek " + std::to_string(c.frame) + ": the clip has " + std::to_string(frame_count) +
              " frames");
}

bool WaitForPasses(App* app, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  Session* session = app->session();
  if (session == nullptr) return false;
  app->WaitForCurrent(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::shared_ptr<const ClipHistory> h = session->History();
    const ShownFramePtr f = session->Latest();
    const bool pass_done = h && h->track_export && h->params_version == app->params_version();
    const bool current = f && f->result && f->result->frame_index == app->state().current_frame &&
                         f->params_version == app->params_version() && !f->approximate;
    if (pass_done && current && !session->Busy()) {
      app->RunFrame(1.0 / 60);  // puts it on screen
      return true;
    }
    // The pass runs on the worker; drawing meanwhile would only take its CPU.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void RunScript(const std::vector<ScriptCommand>& script, App* app, double wait_timeout_s) {
  const auto wait = [&](const ScriptCommand& c) {
    if (!WaitForPasses(app, wait_timeout_s))
      throw Error(ExitCode::kFailure, "script line " + std::to_string(c.line) +
                                          ": the passes did not finish within " +
                                          std::to_string(static_cast<int>(wait_timeout_s)) + " s");
  };
  for (const ScriptCommand& c : script) {
    switch (c.kind) {
      case ScriptCommand::Kind::kSet:
        app->Apply(cmd::SetParam{c.key, c.value});
        break;
      case ScriptCommand::Kind::kUndo:
        app->Apply(cmd::Undo{});
        break;
      case ScriptCommand::Kind::kRedo:
        app->Apply(cmd::Redo{});
        break;
      case ScriptCommand::Kind::kSeek:
        app->Apply(cmd::Seek{c.frame - 1});
        break;
      case ScriptCommand::Kind::kWait:
        wait(c);
        break;
      case ScriptCommand::Kind::kExport:
        wait(c);
        if (!app->ExportTracks(c.path)) throw Error(ExitCode::kOutputError, app->state().status);
        break;
      case ScriptCommand::Kind::kScreenshot: {
        app->WaitForCurrent(wait_timeout_s);
        app->RunFrame(1.0 / 60);
        const cv::Mat rgba = app->target()->ReadPixels();
        cv::Mat bgra;
        cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
        std::vector<unsigned char> png;
        cv::imencode(".png", bgra, png);
        WriteFileAtomic(c.path,
                        std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
        break;
      }
      case ScriptCommand::Kind::kPin:
        wait(c);
        if (!app->PinA()) throw Error(ExitCode::kFailure, app->state().status);
        break;
      case ScriptCommand::Kind::kCompare: {
        wait(c);
        TrackDiff diff;
        if (!app->CompareWithA(&diff))
          throw Error(ExitCode::kFailure,
                      "script line " + std::to_string(c.line) + ": compare: no pinned A or B");
        WriteFileAtomic(c.path, FormatTrackDiff(diff));
        break;
      }
      case ScriptCommand::Kind::kSplit:
        app->Apply(cmd::SetSplitAB{c.value != 0});
        if (app->state().split_ab != (c.value != 0))
          throw Error(ExitCode::kFailure,
                      "script line " + std::to_string(c.line) + ": " + app->state().status);
        break;
      case ScriptCommand::Kind::kTab:
        app->ShowTab(c.key, c.path);
        app->RunFrame(1.0 / 60);  // the tab comes to the front
        break;
      case ScriptCommand::Kind::kQuit:
        return;
    }
    app->RunFrame(1.0 / 60);
  }
}

}  // namespace aw::ui
