#!/usr/bin/env python3
"""Writes the binary members of the bad-input corpus (tests/data/bad/MANIFEST). Deterministic: the
committed files are its output, and rerunning it rewrites them byte for byte."""
import random
from pathlib import Path

here = Path(__file__).resolve().parent
rng = random.Random(9)  # issue 9

# Random bytes where a scene, an OBJ and an MTL are expected.
(here / "random-bytes.json").write_bytes(bytes(rng.randrange(256) for _ in range(4096)))
(here / "random-bytes.obj").write_bytes(bytes(rng.randrange(256) for _ in range(4096)))
(here / "random-bytes.mtl").write_bytes(bytes(rng.randrange(256) for _ in range(4096)))
# An OBJ whose mtllib is the random MTL, ahead of a valid triangle.
(here / "random-mtl.obj").write_bytes(b"mtllib random-bytes.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n")
# NUL bytes inside a JSON string and after the document.
(here / "nul-bytes.json").write_bytes(b'{"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"output": "a\x00b.png"}}\x00\x00')
# A JSON document nested 100000 arrays deep: a recursive parser or destructor would overflow its stack.
(here / "deep-nesting.json").write_bytes(b"[" * 100000 + b"]" * 100000)
# A NUL inside an out-of-range face index: the message quotes the token, which must not end there.
(here / "index-with-nul.obj").write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\x00x\n")
