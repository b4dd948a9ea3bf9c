// vibiso info: describe any vibiso HDF5 file (docs/cli.md (vibiso info)).
#include <cstdio>
#include <memory>
#include <string>

#include "cli.h"
#include "vibiso/files/file_info.h"

namespace vibiso::cli {

void RegisterInfo(CLI::App& app, GlobalFlags& flags) {
  auto path = std::make_shared<std::string>();
  auto options = std::make_shared<FileInfoOptions>();
  CLI::App* sub = app.add_subcommand(
      "info",
      "Describe a vibiso HDF5 file (log, model, ...): schema, duration, sample rate, every "
      "time series with channel names, units and per-channel RMS, groups and provenance.");
  sub->add_option("file", *path, "The .h5 file to describe")->required()->type_name("FILE");
  sub->add_flag("--json", flags.json, "Print the description as JSON on stdout");
  sub->add_flag("-q,--quiet", flags.quiet, "No progress line on stderr");
  SetExamples(sub, {"vibiso info log.h5", "vibiso info model.h5 --json"});
  sub->callback([path, options, &flags] {
    options->progress = !flags.quiet;
    const FileInfo info = DescribeFile(*path, *options);
    if (flags.json) {
      std::printf(
          "%s\n",
          info.ToJson().dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    } else {
      std::fputs(info.ToText().c_str(), stdout);
    }
  });
}

}  // namespace vibiso::cli
