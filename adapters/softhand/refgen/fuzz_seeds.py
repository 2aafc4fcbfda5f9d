"""Seeds for the fuzz target softhand_frames: every python-canopen reference
frame (tests/data/canopen_frames.json) as one record each, in the record
format of `ergo_softhand::fuzzing`.

    python3 adapters/softhand/refgen/fuzz_seeds.py

(The session seed, a whole boot-to-grasp exchange, is written by
`cargo test -p ergo-softhand --test sim_hand -- --ignored write_fuzz_session_seed`.)
"""

import hashlib
import json
import os

here = os.path.dirname(__file__)
frames = json.load(open(os.path.join(here, "..", "tests", "data", "canopen_frames.json")))["frames"]
corpus = os.path.join(here, "..", "..", "..", "fuzz", "corpus", "softhand_frames")
os.makedirs(corpus, exist_ok=True)
for f in frames:
    data = bytes.fromhex(f["data"])
    record = bytes([len(data)]) + f["id"].to_bytes(2, "big") + data
    name = hashlib.sha1(record).hexdigest()
    with open(os.path.join(corpus, name), "wb") as out:
        out.write(record)
print(f"{len(frames)} seeds -> {os.path.normpath(corpus)}")
