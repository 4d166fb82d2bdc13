#!/usr/bin/env python3
"""Writes the hand-made seeds of the .pcd fuzz corpus (tests/fuzz/corpus/pcd/ok_*, bad_*).

Small clouds in every encoding PCL reads (ascii, binary, binary_compressed), organized and not,
with holes, extra fields and old headers, a 16 x 12 crop of the real capture
tests/data/real/milk_cartoon_all_small_clorox.pcd, and malformed files (bad_*) that must be
rejected. Usage: tests/fuzz/make_pcd_seeds.py [OUT_DIR]
"""
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def lzf_decompress(data, out_len):
    out = bytearray()
    i = 0
    while i < len(data):
        ctrl = data[i]
        i += 1
        if ctrl < 32:  # literal run
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
        else:  # back reference
            n = ctrl >> 5
            if n == 7:
                n += data[i]
                i += 1
            ref = len(out) - ((ctrl & 0x1f) << 8) - data[i] - 1
            i += 1
            for k in range(n + 2):
                out.append(out[ref + k])
    assert len(out) == out_len, (len(out), out_len)
    return bytes(out)


def lzf_compress(data):
    """Greedy LZF (liblzf's format): literal runs of up to 32 bytes, references of 3..264."""
    out = bytearray()
    lit = bytearray()
    table = {}
    i = 0

    def flush():
        while lit:
            chunk = lit[:32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
            del lit[:32]

    while i < len(data):
        key = data[i:i + 3]
        ref = table.get(key) if len(key) == 3 else None
        table[key] = i
        if ref is not None and i - ref - 1 < 8192:
            n = 3
            while i + n < len(data) and n < 264 and data[ref + n] == data[i + n]:
                n += 1
            flush()
            off = i - ref - 1
            length = n - 2
            if length < 7:
                out.append((length << 5) | (off >> 8))
            else:
                out.append((7 << 5) | (off >> 8))
                out.append(length - 7)
            out.append(off & 0xff)
            i += n
        else:
            lit.append(data[i])
            i += 1
    flush()
    assert lzf_decompress(bytes(out), len(data)) == data
    return bytes(out)


def header(fields, sizes, types, counts, width, height, data, version="0.7", viewpoint=True):
    lines = ["# .PCD v%s - Point Cloud Data file format" % version, "VERSION %s" % version,
             "FIELDS " + " ".join(fields), "SIZE " + " ".join(map(str, sizes)),
             "TYPE " + " ".join(types), "COUNT " + " ".join(map(str, counts)),
             "WIDTH %d" % width, "HEIGHT %d" % height]
    if viewpoint:
        lines.append("VIEWPOINT 0 0 0 1 0 0 0")
    lines += ["POINTS %d" % (width * height), "DATA " + data]
    return ("\n".join(lines) + "\n").encode()


def xyz_points(width, height):
    """A small organized cloud: a tilted plane 1 m ahead with a hole in every fifth pixel."""
    pts = []
    for v in range(height):
        for u in range(width):
            if (u + v * width) % 5 == 3:
                pts.append((math.nan, math.nan, math.nan))
            else:
                z = 1.0 + 0.01 * v
                pts.append(((u - width / 2) * z / 400, (v - height / 2) * z / 400, z))
    return pts


def ascii_pcd(pts, width, height):
    body = "".join("%s %s %s\n" % tuple("nan" if math.isnan(c) else "%.5f" % c for c in p)
                   for p in pts)
    return header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, width, height, "ascii") + \
        body.encode()


def binary_pcd(pts, width, height):
    body = b"".join(struct.pack("<fff", *p) for p in pts)
    return header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, width, height, "binary") + body


def compressed_body(columns):
    """binary_compressed: every field's values in a run of their own, LZF-compressed."""
    raw = b"".join(columns)
    packed = lzf_compress(raw)
    return struct.pack("<II", len(packed), len(raw)) + packed


def compressed_pcd(pts, width, height):
    cols = [b"".join(struct.pack("<f", p[k]) for p in pts) for k in range(3)]
    return header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, width, height,
                  "binary_compressed") + compressed_body(cols)


def real_crop(u0=300, v0=200, w=16, h=12):
    """A w x h crop of the real capture (x y z rgba, binary_compressed), written the same way."""
    path = os.path.join(ROOT, "tests/data/real/milk_cartoon_all_small_clorox.pcd")
    blob = open(path, "rb").read()
    start = blob.index(b"DATA binary_compressed\n") + len(b"DATA binary_compressed\n")
    head = blob[:start].decode()
    width = int(head.split("WIDTH ")[1].split()[0])
    height = int(head.split("HEIGHT ")[1].split()[0])
    csize, usize = struct.unpack("<II", blob[start:start + 8])
    raw = lzf_decompress(blob[start + 8:start + 8 + csize], usize)
    n = width * height
    cols = []
    for k in range(4):  # x y z rgba, 4 bytes each
        col = raw[k * 4 * n:(k + 1) * 4 * n]
        cols.append(b"".join(col[4 * ((v0 + v) * width + u0):4 * ((v0 + v) * width + u0 + w)]
                             for v in range(h)))
    return header(["x", "y", "z", "rgba"], [4] * 4, ["F", "F", "F", "U"], [1] * 4, w, h,
                  "binary_compressed") + compressed_body(cols)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "corpus/pcd")
    os.makedirs(out, exist_ok=True)
    pts = xyz_points(8, 6)
    line = xyz_points(10, 1)
    seeds = {
        "ok_ascii_organized.pcd": ascii_pcd(pts, 8, 6),
        "ok_ascii_unorganized.pcd": ascii_pcd(line, 10, 1),
        "ok_binary_organized.pcd": binary_pcd(pts, 8, 6),
        "ok_binary_compressed_organized.pcd": compressed_pcd(pts, 8, 6),
        "ok_real_crop_16x12.pcd": real_crop(),
        # x y z among other fields of other types, with padding and a field of 3 values
        "ok_binary_extra_fields.pcd":
            header(["rgb", "x", "_", "y", "z", "normal"], [4, 4, 1, 4, 4, 4],
                   ["U", "F", "U", "F", "F", "F"], [1, 1, 1, 1, 1, 3], 4, 1, "binary") +
            b"".join(struct.pack("<IfBff3f", 0xff0000, 0.1 * i, 0, 0.2, 1.0 + i, 0, 0, 1)
                     for i in range(4)),
        # version 0.6: no VIEWPOINT
        "ok_ascii_v06.pcd":
            header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 3, 1, "ascii", "0.6", False) +
            b"0 0 1\n0.1 0 1\n0.2 0 1\n",
        "bad_text.pcd": b"this is not a point cloud\n1 2 3\n",
        "bad_no_xyz.pcd": header(["a", "b"], [4, 4], ["F", "F"], [1, 1], 1, 1, "ascii") +
                          b"1 2\n",
        "bad_no_points.pcd": header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 0, 1, "ascii"),
        "bad_truncated_binary.pcd": binary_pcd(pts, 8, 6)[:-40],
        "bad_truncated_compressed.pcd": compressed_pcd(pts, 8, 6)[:-20],
        "bad_truncated_real_capture.pcd": open(os.path.join(
            ROOT, "tests/data/real/milk_cartoon_all_small_clorox.pcd"), "rb").read()[:2048],
        "bad_points_mismatch.pcd":
            header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 4, 2, "ascii").replace(
                b"POINTS 8", b"POINTS 9") + b"0 0 1\n" * 8,
        "bad_size_count_mismatch.pcd":
            b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
            b"POINTS 1\nDATA ascii\n0 0 1\n",
        # PCL reads header lines after DATA: these would make it allocate 100 GB
        "bad_header_lines_after_data.pcd":
            header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 1, 1, "ascii") +
            b"# more\nSIZE 8 8 8\nCOUNT 1000 1000 1000\nPOINTS 2000000000\n0 0 1\n",
        "bad_control_characters.pcd":
            header(["x", "y\x0bq", "z"], [4] * 3, ["F"] * 3, [1] * 3, 1, 1, "ascii") + b"0 0 1\n",
        "bad_unknown_data.pcd": header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 1, 1,
                                       "zipped") + b"0 0 1\n",
    }
    for name, data in sorted(seeds.items()):
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
    print("wrote %d seeds to %s" % (len(seeds), out))


if __name__ == "__main__":
    main()
