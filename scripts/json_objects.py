#!/usr/bin/env python3
"""Prints every JSON object in its input (stdin), one per line with sorted keys, skipping the
text between them (a stage's non-JSON output). Used by json_snapshot.sh and
json_measured_snapshot.sh to keep the summaries of a run."""
import json
import sys

text = sys.stdin.read()
decoder = json.JSONDecoder()
i = 0
while True:
    j = text.find("{", i)
    if j < 0:
        break
    try:
        obj, i = decoder.raw_decode(text, j)
    except ValueError:
        i = j + 1
        continue
    print(json.dumps(obj, sort_keys=True))
