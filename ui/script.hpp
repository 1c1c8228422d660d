// Scripted sessions (`aerowatch gui CLIP --script FILE`): the tool run headless through a file of
// the commands its panels emit, one per line:
//   set KEY=VALUE   a parameter change (cmd::SetParam), the value as `--set` takes it, in range
//   undo / redo     back to the parameters before the last change, or forward again
//                   (cmd::Undo, cmd::Redo: Ctrl+Z, Ctrl+Shift+Z); with nothing to undo/redo, an
//                   error
//   seek FRAME      go to 1-based frame FRAME (cmd::Seek)
//   wait            until every pass in flight has finished (the whole-clip pass under the
//                   current parameters, and the current frame on screen)
//   export DIR      waits as `wait`, then writes tracks.csv, events.json and frames.csv as
//                   `aerowatch track --out DIR` writes them (cmd::ExportTracks)
//   screenshot FILE a PNG of the whole window
//   pin             waits as `wait`, then pins the current parameters' pass as A (cmd::PinA)
//   compare FILE    waits as `wait`, then writes A (pinned) against the current pass (B) as
//                   FormatTrackDiff lines (tracks and warnings gained and lost, matched tracks);
//                   an error when nothing is pinned
//   split on|off    the split A/B view (cmd::SetSplitAB, key A): A's tracks beside B's; `on`
//                   needs a `pin` line before it
//   tab NAME [TEXT] brings a side-panel tab to the front (Layers, Parameters, Tracks,
//                   Inspector, Sweep); for Parameters, TEXT is typed into its search box
//   quit            ends the script (the lines after it are still checked)
// Blank lines and lines starting with '#' are skipped; words are separated by spaces.
#pragma once

#include <string>
#include <vector>

#include "core/params/params.hpp"
#include "ui/app.hpp"

namespace aw::ui {

struct ScriptCommand {
  enum class Kind {
    kSet,
    kUndo,
    kRedo,
    kSeek,
    kWait,
    kExport,
    kScreenshot,
    kPin,
    kCompare,
    kSplit,
    kTab,
    kQuit
  };
  Kind kind = Kind::kWait;
  int line = 0;      // 1-based line in the file
  std::string key;   // kSet; kTab: the tab's name (path: the search text)
  double value = 0;  // kSet; kSplit: 1 on, 0 off
  int frame = 0;     // kSeek: 1-based
  std::string path;  // kExport (folder), kScreenshot, kCompare (file)
};

// Parses a script. Throws aw::Error(kUsage) "NAME:LINE: ..." for an unknown command, a missing
// or extra argument, an unknown key, a value that does not parse or is out of range, a
// change that leaves the parameters (starting from `initial`) invalid, or an undo/redo with
// nothing to undo/redo.
std::vector<ScriptCommand> ParseScript(const std::string& text, const std::string& name,
                                       const Params& initial);

// Checks what needs the opened clip (seek frames within it): throws aw::Error(kUsage)
// "NAME:LINE: ..." naming the first bad line.
void CheckScript(const std::vector<ScriptCommand>& script, const std::string& name,
                 int frame_count);

// Runs a parsed script on an App with a clip open. Throws aw::Error for a failed export or
// screenshot (kOutputError), or a wait that did not end within `wait_timeout_s` (kFailure).
void RunScript(const std::vector<ScriptCommand>& script, App* app, double wait_timeout_s = 900);

// Blocks until the App's session has no request queued or running, the whole-clip pass under
// the current parameters is complete, and the current frame under them is on screen (running
// UI frames meanwhile). False on timeout.
bool WaitForPasses(App* app, double timeout_s);

}  // namespace aw::ui
