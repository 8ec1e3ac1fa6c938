#!/usr/bin/python3
"""The JSON Schema and the program's key tables say the same thing (the schema
is generated from the tables by `ibvs keys --schema`; this checks the generator
by another route, through the tables' text listing): every key
that `ibvs keys --tsv` and `ibvs estimators NAME --tsv` list is in the schema
with the same type, choices and range, and the schema has no key the program
would reject. Both directions, so a key added to either side alone fails.

  check_keys.py SCHEMA IBVS
"""
import json
import math
import re
import subprocess
import sys

schema = json.load(open(sys.argv[1]))
ibvs = sys.argv[2]
problems = []


def tsv(*args):
    out = subprocess.run([ibvs, *args, "--tsv"], check=True, capture_output=True, text=True).stdout
    rows = [line.split("\t") for line in out.splitlines() if line]
    assert all(len(r) == 5 for r in rows), f"ibvs {' '.join(args)} --tsv: not 5 columns"
    return rows


def resolve(node):
    while isinstance(node, dict) and "$ref" in node:
        node = schema["$defs"][node["$ref"].split("/")[-1]]
    return node


def alternatives(node):
    """node itself and every branch of oneOf/anyOf/allOf (then-parts too)."""
    node = resolve(node)
    out = [node]
    for k in ("oneOf", "anyOf", "allOf"):
        for alt in node.get(k, []):
            alt = resolve(alt)
            out += alternatives(alt.get("then", alt))
    return out


def children(node, name):
    if name == "N":
        return [resolve(a["items"]) for a in alternatives(node) if isinstance(a.get("items"), dict)]
    return [a["properties"][name] for a in alternatives(node) if name in a.get("properties", {})]


def lookup(root, path):
    nodes = [root]
    for part in path.split("."):
        nodes = [c for n in nodes for c in children(n, part)]
    return [resolve(n) for n in nodes]


def close(a, b):
    return a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= 1e-9 * max(abs(a), abs(b)))


def matches(node, typ, rng):
    """'' when node agrees with the table's type and range, else what differs."""
    want = {"a number": "number", "an integer": "integer", "a string": "string", "true or false": "boolean",
            "an object": "object"}
    alts = alternatives(node)
    types = {a.get("type") for a in alts} - {None}
    if typ.startswith("one of"):
        choices = set(re.findall(r'"([^"]*)"', typ))
        enums = [set(a["enum"]) for a in alts if "enum" in a] + [{a["const"]} for a in alts if "const" in a]
        if not enums:
            return f"schema has no enum (table: {sorted(choices)})"
        if choices != set().union(*enums):
            return f"choices {sorted(set().union(*enums))} vs table {sorted(choices)}"
    elif typ.startswith("a number, or an array"):  # per point: both forms, the range on each number
        if not {"number", "array"} <= types:
            return f"type {types} vs table {typ}"
        node = next(a for a in alts if a.get("type") == "number")
    elif typ.startswith("an array"):
        if "array" not in types:
            return f"type {types} vs table {typ}"
        m = re.match(r"an array of (\d+)", typ)
        if m and not any(a.get("minItems") == a.get("maxItems") == int(m[1]) for a in alts):
            return f"not exactly {m[1]} items"
    elif want.get(typ) not in types:
        return f"type {types} vs table {typ!r}"
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    m = re.fullmatch(r"must be in ([\[(])(\S+), (\S+)([\])])", rng)
    if m:
        lo, hi, lo_open, hi_open = float(m[2]), float(m[3]), m[1] == "(", m[4] == ")"
    elif rng:
        m = re.fullmatch(r"must be (>=|>|<=|<) (\S+)", rng)
        if not m:
            return f"cannot read the table's range {rng!r}"
        v = float(m[2])
        if m[1][0] == ">":
            lo, lo_open = v, m[1] == ">"
        else:
            hi, hi_open = v, m[1] == "<"
    node = resolve(node)
    if node.get("type") == "array" and isinstance(node.get("items"), dict):
        node = resolve(node["items"])  # a pair: the range is each element's
    s_lo = node.get("exclusiveMinimum", node.get("minimum", -math.inf))
    s_hi = node.get("exclusiveMaximum", node.get("maximum", math.inf))
    if not (close(lo, s_lo) and close(hi, s_hi) and lo_open == ("exclusiveMinimum" in node)
            and hi_open == ("exclusiveMaximum" in node)):
        return f"range {node.get('minimum', node.get('exclusiveMinimum'))}..{s_hi} vs table {rng!r}"
    return ""


def check(rows, root, where):
    for path, typ, _default, rng, _help in rows:
        nodes = lookup(root, path)
        if not nodes:
            problems.append(f"{where}{path}: listed by ibvs, missing from the schema")
        elif typ.startswith("one of"):  # a choice split over branches (points.generator) counts as one
            merged = {"enum": [v for n in nodes for a in alternatives(n) for v in a.get("enum", [a.get("const")])
                               if v is not None]}
            if matches(merged, typ, rng):
                problems.append(f"{where}{path}: {matches(merged, typ, rng)}")
        elif all(matches(n, typ, rng) for n in nodes):
            problems.append(f"{where}{path}: {matches(nodes[0], typ, rng)}")


def schema_keys(node, prefix, skip=()):
    """Every key path the schema names below node (array items as N)."""
    out = set()
    for alt in alternatives(node):
        for name, child in alt.get("properties", {}).items():
            if name in skip:
                continue
            out.add(prefix + name)
            out |= schema_keys(child, prefix + name + ".")
        items = alt.get("items")
        if isinstance(items, dict) and resolve(items).get("properties"):
            out |= schema_keys(items, prefix + "N.")
    return out



def problems_of(candidate):
    global schema, problems
    schema, problems = candidate, []
    core = [r for r in tsv("keys") if not r[0].startswith(("estimator.", "features."))]
    check(core, schema, "")
    listed = {r[0] for r in core}
    extra = schema_keys(schema, "", skip=("estimator", "features")) - listed
    problems += [f"{k}: in the schema, unknown to ibvs" for k in sorted(extra)]

    estimator = resolve(schema["properties"]["estimator"])
    names = sorted(set(re.findall(r'"([^"]*)"', next(r[1] for r in tsv("keys") if r[0] == "estimator.type"))))
    for name in names:
        rows = [r for r in tsv("estimators", name)]
        branch = [resolve(a["then"]) for a in estimator.get("allOf", [])
                  if name in a["if"]["properties"]["type"].get("enum", [a["if"]["properties"]["type"].get("const")])]
        if not branch:
            problems.append(f"estimator {name}: no branch in the schema")
            continue
        root = {"properties": {"estimator": {"properties": branch[0].get("properties", {})}}}
        check(rows, root, f"estimator {name}: ")
        extra = {"estimator." + k for k, v in branch[0].get("properties", {}).items() if v is not True} - {r[0] for r in rows}
        problems += [f"estimator {name}: {k} in the schema, unknown to ibvs" for k in sorted(extra)]

    # /features: `ibvs keys` lists every family's keys under features.; each
    # must be in some family's branch, and every branch key must be listed.
    features = resolve(schema["properties"]["features"])
    rows = [r for r in tsv("keys") if r[0].startswith("features.") and r[0] != "features.type"]
    branches = [resolve(a["then"]).get("properties", {}) for a in features.get("allOf", [])]
    for row in rows:
        if not any(not matches_all(row, b) for b in branches):
            problems.append(f"features: {row[0]} listed by ibvs, in no family's branch with its type and range")
    listed_f = {r[0] for r in rows}
    extra = {"features." + k for b in branches for k, v in b.items() if v is not True} - listed_f
    problems += [f"features: {k} in the schema, unknown to ibvs" for k in sorted(extra)]
    return problems


def matches_all(row, branch):
    """'' when the branch holds the row's key with its type and range."""
    node = branch.get(row[0].split(".", 1)[1])
    if node is None:
        return "missing"
    return matches(node, row[1], row[3])


original = schema
found = problems_of(original)
for p in found:
    print(p)
print(f"the schema against ibvs's key tables: {len(found)} problem(s)")

# The check can fail: each of these edits of the schema must be caught.
edits = {
    "a gpf key dropped": lambda s: [a for a in s["properties"]["estimator"]["allOf"]
                                    if a["if"]["properties"]["type"].get("const") == "gpf"][0]["then"]["properties"].pop("particles"),
    "a family's key dropped": lambda s: [a for a in s["properties"]["features"]["allOf"]
                                         if a["if"]["properties"]["type"].get("const") == "2half"][0]["then"]["properties"].pop("point"),
    "a key ibvs does not know": lambda s: s["properties"]["monte_carlo"]["properties"].update(trails={"type": "integer"}),
    "a range changed": lambda s: s["properties"]["control"]["properties"]["gain"].update(exclusiveMinimum=1),
    "a choice missing": lambda s: s["properties"]["control"]["properties"]["interaction"].update(enum=["current"]),
}
missed = []
for what, edit in edits.items():
    broken = json.loads(json.dumps(original))
    edit(broken)
    if not problems_of(broken):
        missed.append(what)
        print(f"the check misses {what}")
print(f"{len(edits)} broken schemas checked, {len(missed)} missed")
sys.exit(1 if found or missed else 0)
