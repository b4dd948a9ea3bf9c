#!/usr/bin/env python3
"""docs/hdf5-schema.md against the files vibiso writes: every name the page documents is read,
by that name, from a file of its kind and method, and every dataset a file holds is documented.

The names are extracted from the page itself (member tables and "Attributes:" lines, section by
section), so the page and the writers cannot drift apart unnoticed. The page's Python snippets
(sections 3, 5 and 6) are run against the same files.

  schema_doc_test.py VIBISO SRC_DIR WORK_DIR
"""
import contextlib
import fnmatch
import io
import json
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

VIBISO, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
DOC = os.path.join(SRC, "docs", "hdf5-schema.md")
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


# --- the files -----------------------------------------------------------------------------
def run(*args):
    cmd = [VIBISO, "-q"] + list(args)
    r = subprocess.run(cmd, cwd=WORK, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("schema_doc_test: %s failed (%d): %s" % (" ".join(cmd), r.returncode, r.stderr))


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
# (path, kind, method): the log, a model of every method, a feedforward file of every method and
# a replay of every method.
run("simulate", "--scenario", "uqp-120hz", "--duration", "3", "-o", "log.h5")
run("simulate", "--scenario", "uqp-120hz", "--duration", "1", "--seed", "7", "-o", "log2.h5")
run("identify", "log.h5", "--order", "20", "--validate", "log2.h5", "-o", "clearbox.h5")
run("identify", "log.h5", "--order", "auto", "-o", "clearbox_auto.h5")
run("identify", "log.h5", "--method", "okid", "--order", "20", "--plant-order", "38",
    "--allow-unstable", "-o", "okid.h5")
run("identify", "log.h5", "--method", "okid", "--order", "20", "--plant-order", "38",
    "--disturbance-frequencies", "120", "--allow-unstable", "-o", "okid_tones.h5")
run("identify", "log.h5", "--method", "frf", "-o", "frf.h5")
run("simulate", "--scenario", "random-mimo-small", "-o", "small.h5")
run("identify", "small.h5", "--method", "n4sid", "--block-rows", "10", "--plant-order", "8",
    "-o", "n4sid.h5")
run("synthesize", "clearbox.h5", "--method", "melms", "--log", "log.h5", "-o", "ff-melms.h5")
run("synthesize", "clearbox.h5", "--method", "sincos", "-o", "ff-sincos.h5")
run("synthesize", "clearbox.h5", "--method", "basis", "-o", "ff-basis.h5")
run("synthesize", "clearbox.h5", "--method", "fdcb", "--allocation", "qp", "--u-max", "5",
    "-o", "ff-fdcb.h5")
run("synthesize", "clearbox.h5", "--method", "adjoint", "--frequencies", "120", "--period", "50",
    "-o", "ff-adjoint.h5")
run("simulate", "--scenario", "sdof-microgravity", "--duration", "60", "-o", "micro.h5")
run("lqff", "--plant-model", "sdof-accel", "--log", "micro.h5", "--rho", "1e3", "--w11", "1e-3",
    "--w22", "0", "-o", "ff-lqff.h5")
for m in ["melms", "sincos", "basis", "fdcb", "adjoint"]:
    run("replay", "--model", "clearbox.h5", "--ff", "ff-%s.h5" % m, "--log", "log.h5",
        "-o", "replay-%s.h5" % m)
run("replay", "--ff", "ff-lqff.h5", "--log", "micro.h5", "--tones", "0.1,1",
    "--divergence-db", "80", "-o",
    "replay-lqff.h5")

FILES = [("log.h5", "log", None), ("micro.h5", "log", None)]
FILES += [(m + ".h5", "model", m) for m in ["clearbox", "okid", "frf", "n4sid"]]
FILES += [("clearbox_auto.h5", "model", "clearbox"), ("okid_tones.h5", "model", "okid")]
METHODS = ["melms", "sincos", "basis", "fdcb", "adjoint", "lqff"]
FILES += [("ff-%s.h5" % m, "ff", m) for m in METHODS]
FILES += [("replay-%s.h5" % m, "replay", m) for m in METHODS]


# --- the page ------------------------------------------------------------------------------
def split_sections(text):
    """{kind: [(heading, body)]} for sections 1-5, split at ### headings."""
    kinds = {"1": "common", "2": "log", "3": "model", "4": "ff", "5": "replay"}
    out = {}
    for m in re.finditer(r"^## (\d)\. (.*?)$(.*?)(?=^## |\Z)", text, re.M | re.S):
        kind = kinds.get(m.group(1))
        if kind is None:
            continue
        parts = re.split(r"^### ", m.group(3), flags=re.M)
        out[kind] = [("", parts[0])] + [
            (p.split("\n", 1)[0], p.split("\n", 1)[1] if "\n" in p else "") for p in parts[1:]
        ]
    return out


def strip_parens(s):
    """Drops parenthesised text (values and remarks inside "Attributes:" lines)."""
    out, depth = [], 0
    for c in s:
        if c == "(":
            depth += 1
        elif c == ")":
            depth = max(0, depth - 1)
        elif depth == 0:
            out.append(c)
    return "".join(out)


def expand(cell):
    """The names a first-column cell documents: `a/b`, `c` -> a/b, a/c; `m/{A,B}` -> m/A, m/B;
    `Kf_0` ... `Kf_R` -> Kf_*; `<k>` -> *."""
    cell = cell.replace("\\|", "|")
    names = re.findall(r"`([^`]+)`", strip_parens(cell))
    if re.search(r"`\s*\.\.\.\s*`", cell):
        a = names[0]
        names = [re.sub(r"_[^_]*$", "_*", a)]
    out, parent = [], ""
    for i, n in enumerate(names):
        n = re.sub(r"<[^>]+>", "*", n)
        if i == 0 and "/" in n:
            parent = n.rsplit("/", 1)[0] + "/"
        elif i > 0 and "/" not in n:
            n = parent + n
        brace = re.match(r"(.*)\{([^}]*)\}(.*)", n)
        if brace:
            out += [brace.group(1) + x.strip() + brace.group(3) for x in brace.group(2).split(",")]
        else:
            out.append(n)
    return [n for n in out if n and n != "..."]


OPTIONAL_WORDS = re.compile(r"\b(optional|absent|older files lack|may be)\b|^no$|^when ", re.I)


def entries(kind, heading, body):
    """(group, name, what, optional, cond) for every name of one ### subsection. what is
    'attr', 'dataset', 'group' or 'any'."""
    group = "/"
    cond = None
    m = re.match(r"`(/[^`]*)`", heading)
    if m:
        group = m.group(1).rstrip("/") or "/"
        group = group.split(",")[0]
    if kind == "log" and heading.startswith("`/u`"):
        group = "/"
    mc = re.search(r"\(methods? (.*?)\)", heading)
    if mc:
        cond = re.findall(r"`([^`]+)`", mc.group(1))
    if "--order auto" in heading:
        cond = ["order_auto"]
    if "--validate" in heading:
        cond = ["validate"]
    if heading.startswith("`/fir`") or heading.startswith("`/frf`"):
        group = "/"
    out = []
    # "Attributes: `a`, `b` (...), ..." lines: attributes of the subsection's group.
    for para in re.split(r"\n\s*\n", body):
        if para.startswith("Attributes:") or para.startswith("`/frf` attributes:"):
            text = strip_parens(para.split(":", 1)[1].split(".\n")[0].split(". ")[0])
            for n in re.findall(r"`([^`]+)`", text):
                out.append((group, n, "attr", False, cond))
    # Member tables: the first column names, the kind from a "kind" column or the header.
    for table in re.findall(r"((?:^\|.*\|\s*$\n?)+)", body, re.M):
        rows = [r.strip().strip("|").split(" | ") for r in table.strip().split("\n")]
        rows = [[c.strip() for c in re.split(r"(?<!\\)\|", "|".join(r))] for r in rows]
        header = [h.lower() for h in rows[0]]
        if not header or header[0] not in ("attribute", "member", "dataset"):
            continue
        for r in rows[2:]:
            cells = dict(zip(header, r))
            first = r[0]
            what = "attr" if header[0] == "attribute" else "any"
            kcell = cells.get("kind", "")
            if kcell.startswith("attribute"):
                what = "attr"
            elif kcell.startswith("dataset"):
                what = "dataset"
            elif kcell.startswith("group"):
                what = "group"
            optional = bool(OPTIONAL_WORDS.search(cells.get("required", "")) or
                            OPTIONAL_WORDS.search(cells.get("required in /truth", "")) or
                            re.search(r"\babsent\b|\bonly when\b|\bwhen none\b", r[-1]))
            rcond = cond
            mrc = re.search(r"\(((?:melms|sincos|basis|fdcb|adjoint|lqff)(?:, \w+)*)\)", first)
            if mrc:
                rcond = [x.strip() for x in mrc.group(1).split(",")]
            attr_of = re.search(r"`([^`]+)` \(attributes?\b(?: `([^`]+)`)?", first)
            if attr_of and attr_of.group(2):
                out.append((group, attr_of.group(1), "any", optional, rcond))
                out.append((join(group, attr_of.group(1)), attr_of.group(2), "attr", optional,
                            rcond))
                continue
            lead = re.match(r"attrs? (.*)", first)
            if lead:  # "attr `detrend`", "attrs `a`, `b`": attributes of the section's group
                for n in re.findall(r"`([^`]+)`", strip_parens(lead.group(1))):
                    out.append((group, n, "attr", optional, rcond))
                continue
            members = expand(first)
            for n in members:
                kcol = cells.get("shape", cells.get("kind", ""))
                w = "group" if ("(group" in first or kcol.startswith("group")) else what
                out.append((group, n, w, optional, rcond))
            # "attr `dt`", "attributes `a`, `b` (...)" in a row's meaning: attributes of its
            # member (or, for a row of several members, of their group).
            if header[0] == "attribute":
                continue
            for lst in re.findall(r"\battr(?:ibute)?s?\s+((?:`[^`]+`(?:\s*\([^)]*\))?"
                                  r"(?:,\s*|\s+and\s+)?)+)", r[-1]):
                for n in re.findall(r"`([^`]+)`", strip_parens(lst)):
                    for m_ in members:
                        owner = join(group, m_)
                        out.append((owner, n, "attr_or_parent", optional, rcond))
    return out


def join(group, name):
    return (group.rstrip("/") + "/" + name) if not name.startswith("/") else name


def documented(doc):
    """{kind: [(group or path, attribute name or None, what, optional, cond, origin)]}; origin
    is the kind whose section documents the name, or "common" for section 1."""
    secs = split_sections(doc)
    # Section 1's root attributes and /provenance belong to every kind.
    common = [(h, b) for h, b in secs["common"]
              if h.startswith("Root attributes") or h.startswith("`/provenance`")]
    out = {}
    for kind in ["log", "model", "ff", "replay"]:
        items = []
        sections = [("common", h, b) for h, b in common] + [(kind, h, b) for h, b in secs[kind]]
        for origin, heading, body in sections:
            if heading.startswith("Reading") or heading.startswith("What `ReadLog`"):
                continue
            for group, name, what, optional, cond in entries(kind, heading, body):
                if what in ("attr", "attr_or_parent"):
                    items.append((group, name, what, optional, cond, origin))
                else:
                    items.append((join(group, name), None, what, optional, cond, origin))
        out[kind] = items
    return out


def applies(cond, method, path):
    if cond is None:
        return True
    if cond == ["order_auto"]:
        return "auto" in path
    if cond == ["validate"]:
        return path == "clearbox.h5"
    return method in cond


def find(f, pattern):
    """Objects of f whose path matches the pattern (* = one path component or name part)."""
    pattern = pattern.lstrip("/")
    if "*" not in pattern:
        return [pattern] if pattern in f else []
    found = []
    depth = pattern.count("/")
    f.visit(lambda p: found.append(p)
            if p.count("/") == depth and fnmatch.fnmatchcase(p, pattern) else None)
    return found


def check_file(path, kind, method, items, seen):
    with h5py.File(os.path.join(WORK, path), "r") as f:
        doc_paths = set()
        for group, name, what, optional, cond, origin in items:
            key = (origin, group, name)
            if not applies(cond, method, path):
                continue
            if what in ("attr", "attr_or_parent"):
                hits = find(f, group) if group != "/" else [""]
                if what == "attr_or_parent":
                    hits = hits + [h.rsplit("/", 1)[0] if "/" in h else "" for h in hits]
                doc_paths.add(group.lstrip("/"))
                ok = False
                for h in hits:
                    obj = f[h] if h else f
                    if "*" in name:
                        ok = ok or any(fnmatch.fnmatchcase(a, name) for a in obj.attrs)
                    else:
                        ok = ok or name in obj.attrs
                if ok:
                    seen.add(key)
                elif not optional and hits:
                    fail("%s (%s %s): documented attribute '%s' of %s is missing" %
                         (path, kind, method, name, group))
                elif not optional and not hits and group != "/":
                    # the group itself is checked by its own entry, if it has one
                    pass
            else:
                hits = find(f, group)
                doc_paths.add(group.lstrip("/"))
                if hits:
                    seen.add(key)
                    for h in hits:
                        isgroup = isinstance(f[h], h5py.Group)
                        if what == "group" and not isgroup:
                            fail("%s: %s is documented as a group, the file has a dataset" %
                                 (path, h))
                        if what == "dataset" and isgroup:
                            fail("%s: %s is documented as a dataset, the file has a group" %
                                 (path, h))
                elif not optional:
                    fail("%s (%s %s): documented member /%s is missing" %
                         (path, kind, method, group.lstrip("/")))
        # Every dataset of the file is documented (by its path, or under a documented group
        # that the page describes as a whole, such as a state-space group).
        def undocumented(p, obj):
            if not isinstance(obj, h5py.Dataset):
                return
            for d in doc_paths:
                if fnmatch.fnmatchcase(p, d) or (d and fnmatch.fnmatchcase(p, d + "/*")):
                    return
            fail("%s (%s %s): dataset /%s is not documented in docs/hdf5-schema.md" %
                 (path, kind, method, p))
        f.visititems(undocumented)
        # Section 1: a 2-D dataset with channel_names is a time series when it has
        # sample_rate_hz, and then carries the series' attributes; every other one is a table
        # with named columns, one name per column.
        def series(p, obj):
            if not isinstance(obj, h5py.Dataset) or "channel_names" not in obj.attrs:
                return
            names = obj.attrs["channel_names"]
            if obj.ndim != 2 or len(names) != obj.shape[1]:
                fail("%s:/%s: channel_names has %d entries for shape %s" %
                     (path, p, len(names), obj.shape))
            if "sample_rate_hz" in obj.attrs:
                for a in SERIES_ATTRIBUTES:
                    if a not in obj.attrs:
                        fail("%s:/%s: a time series (sample_rate_hz) without '%s'" % (path, p, a))
        f.visititems(series)


doc = open(DOC, encoding="utf-8").read()
items = documented(doc)
# The attributes section 1 requires of every time series.
_series = dict(split_sections(doc)["common"])["Time-series datasets"]
SERIES_ATTRIBUTES = [n for group, n, what, optional, cond in entries("common", "", _series)
                     if what == "attr" and not optional]
if sorted(SERIES_ATTRIBUTES) != ["channel_names", "description", "sample_rate_hz", "units"]:
    fail("section 1's time-series table parsed as %s" % SERIES_ATTRIBUTES)
seen = set()
for path, kind, method in FILES:
    check_file(path, kind, method, items[kind], seen)

# Every documented name was found in at least one file, so that no stale name hides behind an
# "optional" mark.
names = {(origin, group, name) for its in items.values()
         for group, name, what, optional, cond, origin in its}
checked = len(names)
for origin, group, name in sorted(names, key=str):
    if (origin, group, name) not in seen:
        fail("docs/hdf5-schema.md (%s): '%s' of %s is in no file of this test (stale name?)"
             % (origin, name if name else group, group))
print("schema_doc_test: %d documented names checked in %d files" % (checked, len(FILES)))

# --- what the page says of particular members -------------------------------------------------
# /metrics' json is "the whole report, with the keys of `vibiso replay --json`".
for m in ["fdcb", "sincos"]:
    r = subprocess.run([VIBISO, "--json", "replay", "--model", "clearbox.h5", "--ff",
                        "ff-%s.h5" % m, "--log", "log.h5", "-o", "replay-%s-json.h5" % m],
                       cwd=WORK, capture_output=True, text=True)
    printed = json.loads(r.stdout)
    with h5py.File(os.path.join(WORK, "replay-%s-json.h5" % m), "r") as f:
        stored = json.loads(f["metrics"].attrs["json"])
    missing = sorted(set(printed) - set(stored))
    if missing:
        fail("replay-%s: /metrics json lacks the --json keys %s" % (m, missing))
    for k in ("method", "status", "attenuation_db"):
        if k in stored and k in printed and stored[k] != printed[k]:
            fail("replay-%s: /metrics json %s = %r, --json says %r" % (m, k, stored[k], printed[k]))

# `vibiso info` lists as time series exactly the datasets section 1 calls time series, and
# gives a sample count only for files with a time axis (root n_samples).
for path, kind, method in FILES:
    r = subprocess.run([VIBISO, "--json", "info", path], cwd=WORK, capture_output=True, text=True)
    info = json.loads(r.stdout)
    listed = {s["path"] for s in info["series"]}
    with h5py.File(os.path.join(WORK, path), "r") as f:
        expected = set()
        f.visititems(lambda p, o: expected.add("/" + p) if isinstance(o, h5py.Dataset) and
                     o.ndim == 2 and "channel_names" in o.attrs and "sample_rate_hz" in o.attrs
                     and not p.startswith("evidence/") else None)
        has_axis = "n_samples" in f.attrs
    if listed != expected:
        fail("info %s: series %s, section 1 says %s" % (path, sorted(listed), sorted(expected)))
    if not has_axis and info["n_samples"] is not None:
        fail("info %s: n_samples %r for a file without a time axis" % (path, info["n_samples"]))
    text = subprocess.run([VIBISO, "info", path], cwd=WORK, capture_output=True,
                          text=True).stdout
    if not has_axis and re.search(r"^  samples ", text, re.M):
        fail("info %s prints a sample count for a file without a time axis" % path)
    if re.search(r"samples, the file says", text):
        fail("info %s: %s" % (path, re.search(r".*samples, the file says.*", text).group(0)))

# --- the page's Python snippets -------------------------------------------------------------
snippets = re.findall(r"```python\n(.*?)```", doc, re.S)
renames = {"run.h5": "log.h5", "model.h5": "clearbox.h5", "replay.h5": "replay-fdcb.h5"}
for i, code in enumerate(snippets):
    for a, b in renames.items():
        code = code.replace('"%s"' % a, '"%s"' % b)
    env = {}
    cwd = os.getcwd()
    os.chdir(WORK)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, "docs/hdf5-schema.md snippet %d" % (i + 1), "exec"), env)
    except Exception as e:  # noqa: BLE001 - any failure of the page's code is a test failure
        fail("docs/hdf5-schema.md snippet %d raised %s: %s" % (i + 1, type(e).__name__, e))
    finally:
        os.chdir(cwd)
    if "tones" in env:
        tones = np.asarray(env["tones"])
        if len(tones) != len(np.unique(np.round(tones, 6))):
            fail("docs/hdf5-schema.md snippet %d returns a tone twice: %s" % (i + 1, tones))
        if len(tones) == 0:
            fail("docs/hdf5-schema.md snippet %d finds no tone in the 120 Hz log's model" % (i + 1))
print("schema_doc_test: %d snippets run" % len(snippets))

if failures:
    print("schema_doc_test: %d failures" % len(failures))
    sys.exit(1)
print("schema_doc_test: ok")
