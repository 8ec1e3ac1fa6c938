// ibvs: image-based visual servoing experiments with online depth estimation.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ibvs: image-based visual servoing experiments with online depth estimation.\n"
               "Conventions and file formats: see README.md."};
  app.require_subcommand(1);
  if (argc > 0) ibvs::experiment::set_command_name(argv[0]);  // the commands that messages suggest run this binary
  app.set_version_flag("--version", std::string(ibvs::app::version()));
  std::string command_line;  // recorded in run.json and summary.json
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + ibvs::experiment::shell_word(argv[i]);
  int exit_code = ibvs::app::kOk;
  ibvs::app::setup_run(app, exit_code, command_line);
  ibvs::app::setup_validate(app, exit_code);
  ibvs::app::setup_estimators(app, exit_code);
  ibvs::app::setup_keys(app, exit_code);
  ibvs::app::setup_init(app, exit_code);
  ibvs::app::setup_mc(app, exit_code, command_line);
  ibvs::app::setup_sweep(app, exit_code, command_line);
  ibvs::app::setup_batch(app, exit_code, command_line);
  ibvs::app::setup_merge(app, exit_code, command_line);
  ibvs::app::setup_show(app, exit_code);
  ibvs::app::setup_plot(app, exit_code);
  ibvs::app::setup_man(app, exit_code);  // last: it reads the others' help text
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the parse error
    return code == 0 ? ibvs::app::kOk : ibvs::app::kBadInput;
  }
  return exit_code;
}
