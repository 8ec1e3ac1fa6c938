// ibvs estimators [NAME]: the registered depth estimators, and one
// estimator's keys from the same KeySpec table its parser validates against.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "ibvs/config/reader.hpp"
#include "ibvs/estimation/registry.hpp"

namespace ibvs::app {

namespace {

struct EstimatorsOptions {
  std::string name;
  bool tsv = false;
  bool names = false;
};

int run_estimators(const EstimatorsOptions& o) {
  if (o.names) {
    for (const EstimatorInfo* e : all_estimators()) oprint("{}\n", e->name);
    return kOk;
  }
  if (o.name.empty()) {
    std::size_t w = 4;
    for (const EstimatorInfo* e : all_estimators()) w = std::max(w, e->name.size());
    for (const EstimatorInfo* e : all_estimators()) oprint("{:<{}}  {}\n", e->name, w, e->summary);
    if (!o.tsv) oprint("\nKeys of one: ibvs estimators NAME; choose one: --set estimator.type=NAME\n");
    return kOk;
  }
  const EstimatorInfo* info = find_estimator(o.name);
  if (!info) {
    std::vector<std::string> names;
    std::string known;
    for (const EstimatorInfo* e : all_estimators()) {
      names.emplace_back(e->name);
      known += fmt::format("{}\"{}\"", known.empty() ? "" : ", ", e->name);
    }
    const std::string near = config::nearest(o.name, names);
    eprint("ibvs estimators: unknown estimator \"{}\"{}; expected one of {}\n", o.name,
           near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near), known);
    return kBadInput;
  }
  if (o.tsv) {
    oprint_text(format_key_table(info->keys(), "estimator.", true));
    return kOk;
  }
  oprint("{}: {}\n\n", info->name, info->summary);
  if (info->keys().empty()) {
    oprint("It has no keys besides \"type\".\n");
  } else {
    oprint("Keys of /estimator besides \"type\" (path, type, default, range, then meaning):\n");
    oprint_text(format_key_table(info->keys(), "estimator.", false));
  }
  oprint("\nUse it: --set estimator.type={}", info->name);
  for (const auto& k : info->keys())
    if (k.default_json.empty()) oprint(" --set estimator.{}=VALUE", k.name);
  oprint("\n");
  return kOk;
}

}  // namespace

void setup_estimators(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EstimatorsOptions>();
  CLI::App* sub = app.add_subcommand("estimators", "List the depth estimators, or one estimator's keys");
  sub->add_option("name", o->name, "Estimator whose keys to print (type, default, range, meaning)");
  sub->add_flag("--tsv", o->tsv, "With NAME: one key a line, tab-separated: path, type, default, range, meaning");
  sub->add_flag("--names", o->names, "Only the estimator names, one a line")->group("");  // for completion
  sub->footer(
      "The keys are printed from the table that `ibvs validate` checks them against.\n"
      "Examples:\n"
      "  ibvs estimators\n"
      "  ibvs estimators gpf\n"
      "  ibvs run CONFIG --set estimator.type=noisy --set estimator.relative_error=0.2\n"
      "Exit status: 0 done, 2 unknown estimator.");
  sub->callback([o, &exit_code] { exit_code = guarded([&] { return run_estimators(*o); }); });
}

}  // namespace ibvs::app
