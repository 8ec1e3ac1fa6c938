// ibvs: image-based visual servoing experiments with online depth estimation.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/experiment/records/result_folder.hpp"
#include "version.hpp"

namespace {

using ibvs::app::eprint;

/// The deepest subcommand the command line selected (the app itself when none).
const CLI::App* selected(const CLI::App& app) {
  const CLI::App* cur = &app;
  while (!cur->get_subcommands().empty()) cur = cur->get_subcommands().front();
  return cur;
}

/// "ibvs" or "ibvs show": how messages name the command.
std::string command_of(const CLI::App* a) {
  std::string s;
  for (; a && a->get_parent(); a = a->get_parent()) s = " " + a->get_name() + s;
  return "ibvs" + s;
}

/// The subcommands --help lists (not the hidden ones).
std::vector<std::string> subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App* a) { return !a->get_group().empty(); }))
    names.push_back(s->get_name());
  return names;
}

/// Every spelling of the options --help lists for a: "-o", "--out", ...
std::vector<std::string> option_names(const CLI::App& a) {
  std::vector<std::string> names;
  for (const CLI::Option* o : a.get_options()) {
    if (o->get_group().empty() || (o->get_positional() && !o->nonpositional())) continue;
    for (const auto& n : o->get_snames()) names.push_back("-" + n);
    for (const auto& n : o->get_lnames()) names.push_back("--" + n);
  }
  return names;
}

/// " (did you mean 'X'?)" for a long option or a word (a one-letter option
/// is near every other one).
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  if (word.size() < 2 || (word[0] == '-' && word.rfind("--", 0) != 0)) return "";
  const std::string near = ibvs::config::nearest(word, candidates);
  return near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near);
}

/// How the option named `name` in an error of CLI11 is shown: DIR for a positional.
std::string shown_name(const CLI::App* ctx, const std::string& name, const CLI::Option** found = nullptr) {
  const CLI::Option* o = ctx->get_option_no_throw(name);
  if (found) *found = o;
  if (o && o->get_positional() && !o->nonpositional()) {
    std::string upper = o->get_name(true);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return upper;
  }
  return name;
}

/// CLI11's message for e, said in the terms of the command line ("At Most 1
/// required but received 2" names neither what was expected nor what was found).
std::string explain(const CLI::ParseError& e, const CLI::App& app, const CLI::App* ctx) {
  const std::string what = e.what();
  const std::string cmd = command_of(ctx);
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (what == "A subcommand is required")
      return fmt::format("ibvs: expected a subcommand, one of: {}", fmt::join(subcommand_names(app), ", "));
    if (const auto p = what.rfind(" is required"); p != std::string::npos && p + 12 == what.size()) {
      const CLI::Option* o = nullptr;
      const std::string name = shown_name(ctx, what.substr(0, p), &o);
      return o ? fmt::format("{}: {} is missing (expected: {})", cmd, name, o->get_description())
               : fmt::format("{}: {} is missing", cmd, name);
    }
  }
  if (dynamic_cast<const CLI::ValidationError*>(&e) || dynamic_cast<const CLI::ConversionError*>(&e)) {
    // "config: File does not exist: x": the positional as --help shows it.
    if (const auto colon = what.find(": "); colon != std::string::npos)
      return fmt::format("{}: {}{}", cmd, shown_name(ctx, what.substr(0, colon)), what.substr(colon));
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    const auto colon = what.find(": ");
    const std::string name = what.substr(0, colon);
    const CLI::Option* o = nullptr;
    const std::string shown = shown_name(ctx, name, &o);
    if (const auto at = what.find(": At Most "); o && at != std::string::npos) {
      std::vector<std::string> given;
      for (const auto& r : o->results()) given.push_back(fmt::format("'{}'", r));
      const int most = std::atoi(what.c_str() + at + 10);
      return fmt::format("{}: {} takes {}, found {} ({})", cmd, shown,
                         most == 1 ? std::string("one value") : fmt::format("at most {} values", most), given.size(),
                         fmt::join(given, ", "));
    }
    if (o && (what.find(" missing") != std::string::npos || what.find("At least") != std::string::npos))
      return fmt::format("{}: {} expects a value, found none", cmd, shown);
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&e)) {
    if (const auto p = what.find(" excludes "); p != std::string::npos)
      return fmt::format("{}: {} and {} cannot be given together; give one of them", cmd, what.substr(0, p),
                         what.substr(p + 10));
  }
  return fmt::format("{}: {}", cmd, what);
}

/// What CLI11 left unparsed, one line each: an unknown option or subcommand,
/// or an argument too many. CLI11 reports a missing subcommand or positional
/// before these, which then hides the real mistake.
std::vector<std::string> leftovers(const CLI::App& app, const CLI::App* ctx) {
  std::vector<std::string> lines;
  // Each app of the chain keeps what it could not place: ibvs, then ibvs show, ...
  for (const CLI::App* a = &app; a; a = a->get_subcommands().empty() ? nullptr : a->get_subcommands().front()) {
    const std::string cmd = command_of(a);
    for (const std::string& arg : a->remaining(false)) {
      if (arg == "--") continue;
      if (arg.size() > 1 && arg[0] == '-') {
        const std::string name = arg.substr(0, arg.find('='));
        const std::vector<std::string> own = option_names(*ctx);
        if (a != ctx && std::find(own.begin(), own.end(), name) != own.end())
          lines.push_back(fmt::format("{}: unknown option '{}'; it is an option of '{}': give it after '{}'", cmd,
                                      name, command_of(ctx), ctx->get_name()));
        else
          lines.push_back(fmt::format("{}: unknown option '{}'{}", cmd, name, did_you_mean(name, option_names(*a))));
      } else if (a == &app && ctx == &app) {
        const std::vector<std::string> subs = subcommand_names(app);
        lines.push_back(fmt::format("ibvs: unknown subcommand '{}'{}; expected one of: {}", arg,
                                    did_you_mean(arg, subs), fmt::join(subs, ", ")));
        return lines;  // what follows was meant for that subcommand
      } else {
        lines.push_back(fmt::format("{}: unexpected argument '{}'", cmd, arg));
      }
    }
  }
  return lines;
}

/// Help and version go to stdout, checked like any product; parse errors to
/// stderr, exit 2.
int parse_failed(const CLI::App& app, const CLI::ParseError& e) {
  using namespace ibvs::app;
  if (dynamic_cast<const CLI::CallForHelp*>(&e) || dynamic_cast<const CLI::CallForAllHelp*>(&e) ||
      dynamic_cast<const CLI::CallForVersion*>(&e)) {
    const std::string text = dynamic_cast<const CLI::CallForVersion*>(&e) ? std::string(e.what()) + "\n"
                             : dynamic_cast<const CLI::CallForAllHelp*>(&e) ? app.help("", CLI::AppFormatMode::All)
                                                                             : app.help();
    return guarded([&] {
      oprint_text(text);
      return kOk;
    });
  }
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return kOk;
  if (dynamic_cast<const CLI::RuntimeError*>(&e)) return e.get_exit_code();  // said by whoever threw it
  const CLI::App* ctx = selected(app);
  const std::vector<std::string> extra = leftovers(app, ctx);
  for (const auto& line : extra) eprint("{}\n", line);
  // The unknown word explains a missing subcommand or positional; anything else is a mistake of its own.
  const bool hidden = !extra.empty() && (dynamic_cast<const CLI::ExtrasError*>(&e) ||
                                         (dynamic_cast<const CLI::RequiredError*>(&e) && ctx == &app));
  if (!hidden) eprint("{}\n", explain(e, app, ctx));
  eprint("{}\n", ctx == &app ? std::string("Run 'ibvs --help' for the subcommands.")
                             : fmt::format("Run '{} --help' for its options.", command_of(ctx)));
  return kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  ibvs::app::protect_standard_streams();  // before any file is opened or message written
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
    return parse_failed(app, e);
  }
  // Every subcommand runs in guarded(), which checks stdout; this catches what wrote outside it.
  return ibvs::app::check_stdout(exit_code);
}
