// `aerowatch params`: prints the effective parameters (defaults, a file, --set) as JSON or as
// the descriptor table, or writes them to a file.
#include <cstdio>
#include <iostream>

#include "core/params/params_io.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  aw::cli::ParamsOptions params;
  std::string out;
  bool table = false;
};

int Run(const Opts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  if (!o.out.empty()) {
    aw::SaveParamsFile(params, o.out);
    std::printf("wrote %s\n", o.out.c_str());
    return 0;
  }
  if (!o.table) {
    std::cout << aw::ParamsToJson(params).dump(2) << "\n";
    return 0;
  }
  const aw::Params defaults;
  std::printf("%-36s %-12s %-12s %-22s %s\n", "key", "value", "default", "range", "help");
  for (const aw::ParamInfo& p : aw::ParamTable()) {
    const std::string range =
        aw::FormatParamValue(p, p.min) + ".." + aw::FormatParamValue(p, p.max);
    std::printf("%-36s %-12s %-12s %-22s %.*s%s\n", p.key.c_str(),
                aw::FormatParamValue(p, p.get(params)).c_str(),
                aw::FormatParamValue(p, p.get(defaults)).c_str(), range.c_str(),
                static_cast<int>(p.help.size()), p.help.data(),
                aw::ParamDiffers(p, params, defaults) ? "  [changed]" : "");
  }
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(90, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("params", "print or save the effective parameters");
  aw::cli::AddParamsOptions(sub, &opts->params);
  sub->add_option("--out", opts->out, "write the parameters to this JSON file instead");
  sub->add_flag("--table", opts->table, "print the descriptor table (key, value, range, help)");
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
