// Where the bundled assets (clips, params presets, scenarios) are found at run time. Nothing
// about the source tree is compiled in: the folder is, in this order,
//   1. the one given to SetAssetsDir (the global `--assets DIR` option),
//   2. $AEROWATCH_ASSETS,
//   3. <folder of the executable>/../share/aerowatch/assets (the installed layout),
//   4. <folder of the executable>/share/aerowatch/assets (the link the build makes beside the
//      build's executables, pointing at the source tree's assets/).
// The first that is set (1, 2) or exists (3, 4) wins; a folder given by 1 or 2 must exist.
#pragma once

#include <string>
#include <vector>

namespace aw {

// Fixes the assets folder for this process and its children (it also sets AEROWATCH_ASSETS, so
// `aerowatch gui` hands it to aerowatch-gui). Throws Error(kUsage) when dir is not a folder.
void SetAssetsDir(const std::string& dir);

// The assets folder by the order above, or "" when none is set or exists. Throws Error
// (kInputError) when AEROWATCH_ASSETS names something that is not a folder.
std::string FindAssetsDir();

// FindAssetsDir(), or Error(kInputError) naming every place looked at when it is "".
std::string AssetsDir();

// The places rules 3 and 4 look at, for this executable (absolute paths).
std::vector<std::string> AssetsCandidates();

}  // namespace aw
