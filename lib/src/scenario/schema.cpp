#include "ibvs/scenario/schema.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "ibvs/config/keys.hpp"
#include "ibvs/scenario/blocks.hpp"
#include "ibvs/estimation/registry.hpp"
#include "ibvs/features/registry.hpp"

namespace ibvs::config {

using ojson = nlohmann::ordered_json;

namespace {

// "$schema" and "$comment" are accepted in every object (config/reader.hpp is_annotation).
const char* kAnnotations = "^\\$(schema|comment)$";

ojson bound(double x) {
  // Integral bounds print as integers (4.6e18, not 4.6e+18).
  if (std::floor(x) == x && std::abs(x) < 9.2e18) return static_cast<long long>(x);
  return x;
}

ojson items_of_numbers(const KeySpec& k) {
  ojson n = {{"type", "number"}};
  if (k.lo > -kInf) n[k.lo_open ? "exclusiveMinimum" : "minimum"] = bound(k.lo);
  if (k.hi < kInf) n[k.hi_open ? "exclusiveMaximum" : "maximum"] = bound(k.hi);
  return n;
}

ojson closed_object();

/// The schema of one key that is not a block of its own.
ojson leaf(const KeySpec& k) {
  ojson n;
  switch (k.kind) {
    case Kind::number:
    case Kind::integer:
      n = items_of_numbers(k);
      if (k.kind == Kind::integer) n["type"] = "integer";
      break;
    case Kind::boolean: n = {{"type", "boolean"}}; break;
    case Kind::string:
      if (k.choices.empty()) n = {{"type", "string"}};
      else n = {{"enum", k.choices}};
      break;
    case Kind::vec3: n = {{"$ref", "#/$defs/vec3"}}; break;
    case Kind::vec4: n = {{"type", "array"}, {"minItems", 4}, {"maxItems", 4}, {"items", {{"type", "number"}}}}; break;
    case Kind::pair: n = {{"type", "array"}, {"minItems", 2}, {"maxItems", 2}, {"items", items_of_numbers(k)}}; break;
    case Kind::array_or_file: {
      ojson file = closed_object();
      file["required"] = {"file"};
      file["properties"] = {{"file", {{"type", "string"}, {"minLength", 1}}}};
      n = {{"anyOf", {{{"type", "array"}}, file}}};
      break;
    }
    case Kind::per_point:
      n = {{"anyOf", {items_of_numbers(k), {{"type", "array"}, {"minItems", 1}, {"items", items_of_numbers(k)}}}}};
      break;
    case Kind::array: n = {{"type", "array"}}; break;
    case Kind::object: n = {{"type", "object"}}; break;
  }
  n["description"] = k.help;
  return n;
}

/// A closed object: additionalProperties false, the annotations allowed.
ojson closed_object() {
  return {{"type", "object"}, {"additionalProperties", false}, {"patternProperties", {{kAnnotations, ojson::object()}}}};
}

const Block* find_block(const std::string& path) {
  for (const Block& b : core_blocks())
    if (b.path == path) return &b;
  return nullptr;
}

const Block& block_at(const std::string& path) {
  if (const Block* b = find_block(path)) return *b;
  throw std::logic_error(fmt::format("schema: no key table for the block {}", path));
}

ojson object_of(const std::string& path, KeyTable keys, const std::string& help);

/// A key's schema: a block of its own when a table exists at path/name, else a leaf.
ojson key_schema(const std::string& parent, const KeySpec& k) {
  const std::string path = parent + "/" + k.name;
  if (const Block* b = k.kind == Kind::object ? find_block(path) : nullptr) return object_of(path, b->keys, k.help);
  return leaf(k);
}

ojson object_of(const std::string& path, KeyTable keys, const std::string& help) {
  ojson n = closed_object();
  ojson required = ojson::array(), props = ojson::object();
  for (const KeySpec& k : keys) {
    if (k.default_json.empty()) required.push_back(k.name);
    props[k.name] = key_schema(path, k);
  }
  if (!required.empty()) n["required"] = required;
  if (!help.empty()) n["description"] = help;
  n["properties"] = props;
  return n;
}

/// /points: an array of [X, Y, Z] or one of the generator blocks.
ojson points_schema(const KeySpec& k) {
  ojson alts = ojson::array();
  alts.push_back({{"type", "array"}, {"minItems", 3}, {"items", {{"$ref", "#/$defs/vec3"}}}});
  {
    const Block& b = block_at("/points (file)");
    ojson o = object_of("/points", b.keys, b.help);
    o["properties"]["file"]["minLength"] = 1;
    alts.push_back(o);
  }
  for (const char* gen : {"grid", "cloud"}) {
    const Block& b = block_at(fmt::format("/points ({})", gen));
    ojson o = object_of("/points", b.keys, b.help);
    o["properties"]["generator"] = {{"const", gen}, {"description", o["properties"]["generator"]["description"]}};
    alts.push_back(o);
  }
  return {{"description", k.help}, {"oneOf", alts}};
}

/// /sweep: its vary array holds /sweep/vary/N objects, each with at least one value.
ojson sweep_schema(const KeySpec& k) {
  const Block& b = block_at("/sweep");
  ojson s = object_of("/sweep", b.keys, k.help);
  const Block& axis = block_at("/sweep/vary/N");
  ojson item = object_of("/sweep/vary/N", axis.keys, axis.help);
  item["properties"]["values"]["minItems"] = 1;
  s["properties"]["vary"]["minItems"] = 1;
  s["properties"]["vary"]["items"] = item;
  return s;
}

/// One choice of a block chosen by "type" (an estimator, a feature family).
struct TypedChoice {
  std::string_view name, summary;
  KeyTable keys;
};

/// A block whose "type" picks the branch that lists that choice's keys.
ojson typed_schema(const KeySpec& k, const std::vector<TypedChoice>& choices, const char* type_help, bool required) {
  ojson names = ojson::array(), branches = ojson::array();
  for (const TypedChoice& c : choices) {
    names.push_back(std::string(c.name));
    ojson then = closed_object();
    then.erase("type");
    ojson req = ojson::array(), props = {{"type", true}};
    for (const KeySpec& key : c.keys) {
      if (key.default_json.empty()) req.push_back(key.name);
      props[key.name] = leaf(key);
    }
    if (!req.empty()) then["required"] = req;
    then["description"] = std::string(c.summary);
    then["properties"] = props;
    branches.push_back({{"if", {{"properties", {{"type", {{"const", std::string(c.name)}}}}}}}, {"then", then}});
  }
  ojson o = {{"type", "object"}, {"description", k.help}};
  if (required) o["required"] = {"type"};
  o["properties"] = {{"type", {{"enum", names}, {"description", type_help}}}};
  o["allOf"] = branches;
  return o;
}

/// /estimator: "type" picks the estimator.
ojson estimator_schema(const KeySpec& k) {
  std::vector<TypedChoice> c;
  for (const EstimatorInfo* e : all_estimators()) c.push_back({e->name, e->summary, e->keys()});
  return typed_schema(k, c, "The depth estimator; see `ibvs estimators NAME` for its keys.", true);
}

/// /features: "type" picks the feature family.
ojson features_schema(const KeySpec& k) {
  std::vector<TypedChoice> c;
  for (const FeatureInfo* f : all_features()) c.push_back({f->name, f->summary, f->keys()});
  return typed_schema(k, c, "The feature family; its keys follow (docs/features.md).", true);
}

ojson pose_def() {
  const Block& b = block_at("/initial_pose");
  ojson p = object_of("/initial_pose", b.keys, b.help);
  ojson one = ojson::array();
  for (const KeySpec& k : b.keys)
    if (k.name != "translation") one.push_back({{"required", {k.name}}});
  p["oneOf"] = one;
  return p;
}

}  // namespace

ojson config_schema() {
  ojson s;
  s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  s["$id"] = "https://ibvs.invalid/schema/config.schema.json";
  s["title"] = "ibvs experiment config";
  s["description"] =
      "Config of an ibvs experiment. Generated by `ibvs keys --schema` from the program's key tables, so "
      "every key, type, choice and range here is what `ibvs validate` enforces; the program also checks what "
      "a schema cannot (poses that put points behind the camera, every sweep cell).";
  s.update(closed_object());
  ojson required = ojson::array(), props = ojson::object();
  for (const KeySpec& k : top_fields().table()) {
    if (k.default_json.empty()) required.push_back(k.name);
    if (k.name == "points") props[k.name] = points_schema(k);
    else if (k.name == "estimator") props[k.name] = estimator_schema(k);
    else if (k.name == "features") props[k.name] = features_schema(k);
    else if (k.name == "sweep") props[k.name] = sweep_schema(k);
    else if (k.name == "initial_pose" || k.name == "desired_pose")
      props[k.name] = {{"$ref", "#/$defs/pose"}, {"description", k.help}};
    else props[k.name] = key_schema("", k);
  }
  s["required"] = required;
  s["properties"] = props;
  // /points: required unless the feature family brings its own (lines, circle).
  ojson own = ojson::array();
  for (const FeatureInfo* f : all_features())
    if (f->own_points) own.push_back(std::string(f->name));
  s["allOf"] = {{{"if", {{"required", {"features"}},
                         {"properties", {{"features", {{"required", {"type"}}, {"properties", {{"type", {{"enum", own}}}}}}}}}}},
                 {"then", {{"not", {{"required", {"points"}}}}}},
                 {"else", {{"required", {"points"}}}}}};
  s["$defs"] = {{"vec3", {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}, {"items", {{"type", "number"}}}}},
                {"pose", pose_def()}};
  return s;
}

}  // namespace ibvs::config
