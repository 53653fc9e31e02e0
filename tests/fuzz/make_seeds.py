#!/usr/bin/env python3
"""Seed variants for the fuzzers: each valid file given, plus truncations and a few byte flips.
Usage: make_seeds.py <output folder> <valid file>...  (the fuzzers' starting corpus; what is
committed under corpus/ is the fuzzers' minimised corpus, -merge=1)"""
import os
import random
import sys


def main():
    out, files = sys.argv[1], sys.argv[2:]
    os.makedirs(out, exist_ok=True)
    rng = random.Random(1)
    for f in files:
        data = open(f, "rb").read()
        stem = os.path.basename(f)
        variants = {"": data}
        for cut in sorted({0, 1, 7, 8, 16, 64, len(data) // 3, len(data) // 2, len(data) - 1}):
            if 0 <= cut < len(data):
                variants[f".cut{cut}"] = data[:cut]
        for k in range(8):
            b = bytearray(data)
            for _ in range(1 + k // 2):
                i = rng.randrange(len(b))
                b[i] ^= 1 << rng.randrange(8)
            variants[f".flip{k}"] = bytes(b)
        for suffix, v in variants.items():
            with open(os.path.join(out, stem + suffix), "wb") as o:
                o.write(v)


if __name__ == "__main__":
    main()
