// Sweep files that are not what they claim, keys given twice, shards that do not parse, and a
// merge that would drop points: each is refused before anything is written.
#include "hostile_case.h"

namespace camsim::hostile {

namespace {

const char* kAxis = "axes: [{key: sensor.analogue_gain, values: [1, 2]}]\n";

Case sweep(const char* name, const std::string& sweepYaml, std::vector<std::string> expect,
           const std::string& extraArgs = "", std::string setup = "") {
  return {name, "sweep", {{"scene.yaml", kScene}, {"sweep.yaml", sweepYaml}},
          "sweep sweep.yaml --out out" + extraArgs, 2, std::move(expect), std::move(setup)};
}

}  // namespace

void sweepCases(std::vector<Case>& v) {
  const std::string base = "base: scene.yaml\n";
  // The base.
  v.push_back(sweep("base_is_a_folder", std::string("base: .\n") + kAxis, {"sweep.yaml:1:7: base: ", "is a folder"}));
  v.push_back(sweep("base_is_a_list", std::string("base: [1, 2]\n") + kAxis, {"sweep.yaml:1:7: base: ", "expected the file name of a config"}));
  v.push_back(sweep("base_is_empty", std::string("base:\n") + kAxis, {"sweep.yaml:", "base: ", "got nothing"}));
  v.push_back(sweep("base_is_an_empty_string", std::string("base: ''\n") + kAxis, {"base: ", "expected the file name"}));
  v.push_back(sweep("base_is_a_map", std::string("base: {render: {spp: 1}}\n") + kAxis, {"base: ", "expected the file name"}));
  v.push_back(sweep("base_is_dev_zero", std::string("base: /dev/zero\n") + kAxis, {"base: ", "/dev/zero", "a character device"}));
  v.push_back(sweep("base_is_a_fifo", std::string("base: pipe\n") + kAxis, {"base: ", "a FIFO"}, "", "mkfifo pipe"));
  v.push_back(sweep("base_is_missing", std::string("base: nowhere.yaml\n") + kAxis, {"base: ", "nowhere.yaml", "No such file"}));
  v.push_back({"base_holds_a_list", "sweep", {{"b.yaml", "[1, 2]\n"}, {"sweep.yaml", std::string("base: b.yaml\n") + kAxis}},
               "sweep sweep.yaml --out out", 2, {"base: ", "is not a config"}});
  v.push_back({"base_holds_a_scalar", "sweep", {{"b.yaml", "hello\n"}, {"sweep.yaml", std::string("base: b.yaml\n") + kAxis}},
               "sweep sweep.yaml --out out", 2, {"base: ", "is not a config"}});
  v.push_back({"base_holds_two_documents", "sweep",
               {{"b.yaml", "render: {spp: 1}\n---\nrender: {spp: 2}\n"}, {"sweep.yaml", std::string("base: b.yaml\n") + kAxis}},
               "sweep sweep.yaml --out out", 2, {"b.yaml:2:1: a second YAML document"}});
  // The sweep file itself.
  v.push_back(sweep("sweep_file_holds_two_documents", base + kAxis + "---\n" + kAxis, {"sweep.yaml:3:1: a second YAML document"}));
  v.push_back({"sweep_file_is_a_folder", "sweep", {{"d/x", ""}}, "sweep d --out out", 2, {"d:1:1: ", "is a folder"}});
  v.push_back({"sweep_file_is_a_fifo", "sweep", {}, "sweep pipe --out out", 2, {"pipe:1:1: ", "a FIFO"}, "mkfifo pipe"});
  v.push_back({"sweep_file_is_dev_zero", "sweep", {}, "sweep /dev/zero --out out", 2, {"/dev/zero:1:1: ", "a character device"}});
  v.push_back({"sweep_file_is_missing", "sweep", {}, "sweep nowhere.yaml --out out", 2, {"nowhere.yaml:1:1: cannot open sweep file"}});
  v.push_back(sweep("sweep_file_is_a_list", "[1, 2]\n", {"sweep.yaml:1:1: a sweep file is a map"}));
  v.push_back(sweep("sweep_file_syntax_error", "base: [scene.yaml\n", {"sweep.yaml:", "YAML syntax error"}));
  v.push_back(sweep("sweep_unknown_top_key", base + kAxis + "axis: []\n", {"sweep.yaml:3:1: axis: unknown key"}));
  v.push_back(sweep("sweep_without_axes", base, {"axes: required"}));
  v.push_back(sweep("sweep_with_empty_axes", base + "axes: []\n", {"axes: required"}));
  v.push_back(sweep("sweep_output_switch_not_bool", base + kAxis + "outputs: {raw_png: maybe}\n", {"outputs.raw_png: expected true or false"}));
  v.push_back(sweep("sweep_unknown_output", base + kAxis + "outputs: {tiff: true}\n", {"outputs.tiff: unknown key"}));
  // Keys given twice.
  v.push_back(sweep("key_in_set_and_on_an_axis", base + "set: {sensor.analogue_gain: 2}\n" + kAxis,
                    {"sweep.yaml:3:8: axes[0]: ", "'sensor.analogue_gain' is also given by set"}));
  v.push_back(sweep("key_on_two_axes", base + "axes:\n  - {key: sensor.analogue_gain, values: [1, 2]}\n  - {key: sensor.analogue_gain, values: [4]}\n",
                    {"axes[1]: ", "'sensor.analogue_gain' is also given by axes[0]"}));
  v.push_back(sweep("key_twice_in_a_zip", base + "axes: [{kind: zip, keys: [sensor.analogue_gain, sensor.analogue_gain], values: [[1, 2]]}]\n",
                    {"axes[0]: ", "'sensor.analogue_gain' is given twice on this axis"}));
  v.push_back(sweep("key_twice_in_set", base + "set: {render.spp: 1, render.spp: 2}\n" + kAxis, {"set.render.spp: the key is given twice in set"}));
  v.push_back(sweep("key_in_set_and_a_zip", base + "set: {sensor.exposure_time_ms: 2}\n" +
                                                "axes: [{kind: zip, keys: [sensor.analogue_gain, sensor.exposure_time_ms], values: [[1, 2]]}]\n",
                    {"'sensor.exposure_time_ms' is also given by set"}));
  // Axes.
  v.push_back(sweep("axis_count_too_large", base + "axes: [{kind: linspace, key: sensor.analogue_gain, from: 1, to: 2, count: 2000000}]\n",
                    {"axes[0].count: expected an integer in [1, 1e6]"}));
  v.push_back(sweep("axis_count_not_an_integer", base + "axes: [{kind: linspace, key: sensor.analogue_gain, from: 1, to: 2, count: 2.5}]\n",
                    {"axes[0].count: expected an integer"}));
  v.push_back(sweep("axis_count_zero", base + "axes: [{kind: linspace, key: sensor.analogue_gain, from: 1, to: 2, count: 0}]\n",
                    {"axes[0].count: "}));
  v.push_back(sweep("axes_product_too_large", base + "axes:\n  - {kind: linspace, key: sensor.analogue_gain, from: 1, to: 2, count: 100000}\n"
                                                     "  - {kind: linspace, key: sensor.exposure_time_ms, from: 1, to: 2, count: 100000}\n",
                    {"axes[1]: the sweep would have 1e+10 points, more than 10⁶"}));
  v.push_back(sweep("axis_from_is_nan", base + "axes: [{kind: linspace, key: sensor.analogue_gain, from: .nan, to: 2, count: 3}]\n",
                    {"axes[0].from: expected a finite number"}));
  v.push_back(sweep("axis_to_is_infinite", base + "axes: [{kind: linspace, key: sensor.analogue_gain, from: 1, to: .inf, count: 3}]\n",
                    {"axes[0].to: expected a finite number"}));
  v.push_back(sweep("logspace_from_zero", base + "axes: [{kind: logspace, key: sensor.analogue_gain, from: 0, to: 2, count: 3}]\n",
                    {"axes[0]: logspace needs from > 0"}));
  v.push_back(sweep("axis_unknown_kind", base + "axes: [{kind: spiral, key: sensor.analogue_gain, values: [1]}]\n",
                    {"axes[0].kind: 'spiral' is not one of"}));
  v.push_back(sweep("axis_unknown_key", base + "axes: [{key: sensor.analogue_gain, values: [1], step: 2}]\n", {"axes[0].step: unknown key"}));
  v.push_back(sweep("axis_without_key", base + "axes: [{values: [1, 2]}]\n", {"axes[0]: required key 'key'"}));
  v.push_back(sweep("axis_empty_values", base + "axes: [{key: sensor.analogue_gain, values: []}]\n", {"axes[0].values: expected a non-empty list"}));
  // A grid axis without values made yaml-cpp throw from a const lookup (found by fuzz_sweep).
  v.push_back(sweep("axis_grid_without_values", base + "axes: [{key: sensor.analogue_gain, count: 11}]\n",
                    {"axes[0].values: expected a non-empty list"}));
  v.push_back(sweep("axis_kind_is_a_list", base + "axes: [{kind: [grid], key: sensor.analogue_gain, values: [1]}]\n",
                    {"axes[0].kind: expected a string"}));
  v.push_back(sweep("axis_is_a_number", base + "axes: [3]\n", {"axes[0]: an axis is a map"}));
  v.push_back(sweep("zip_row_too_short", base + "axes: [{kind: zip, keys: [sensor.analogue_gain, sensor.exposure_time_ms], values: [[1]]}]\n",
                    {"axes[0].values[0]: expected 2 values in lockstep"}));
  // The command line.
  for (const auto& [name, shard] : std::vector<std::pair<const char*, const char*>>{
           {"shard_of_three_parts", "0/1/2"}, {"shard_with_a_suffix", "1/2x"}, {"shard_negative", "-1/2"},
           {"shard_index_too_large", "2/2"}, {"shard_count_zero", "0/0"}, {"shard_without_slash", "3"},
           {"shard_in_exponent_form", "1e3/4000"}, {"shard_empty_parts", "/"}, {"shard_huge", "0/99999999999"}})
    v.push_back(sweep(name, base + kAxis, {std::string("--shard ") + shard + ": "}, std::string(" --shard ") + shard));
  v.push_back({"sweep_without_out", "sweep", {{"scene.yaml", kScene}, {"sweep.yaml", base + kAxis}}, "sweep sweep.yaml", 2,
               {"--out is required"}});
  // Merges that would drop points: nothing is written, and the points are named.
  v.push_back({"merge_with_a_shard_missing", "sweep", {{"scene.yaml", kScene}, {"sweep.yaml", base + kAxis}},
               "sweep sweep.yaml --out out --merge", 1, {"--merge out: 1 of 2 points have no result (points 1 (", "--allow-partial"},
               "{camsim} sweep sweep.yaml --out out --shard 0/2 >/dev/null 2>&1; test -d out/points"});
  v.push_back({"merge_with_nothing_run", "sweep", {{"scene.yaml", kScene}, {"sweep.yaml", base + kAxis}},
               "sweep sweep.yaml --out out --merge", 1, {"--merge out: 2 of 2 points have no result"}, "mkdir out"});
  v.push_back({"merge_with_a_corrupt_point", "sweep", {{"scene.yaml", kScene}, {"sweep.yaml", base + kAxis}},
               "sweep sweep.yaml --out out --merge", 1, {"--merge out: 1 of 2 points have no result"},
               "{camsim} sweep sweep.yaml --out out >/dev/null 2>&1 && echo '{\"row\": 5}' > $(ls -d out/points/* | head -1)/metadata.json"});
}

}  // namespace camsim::hostile
