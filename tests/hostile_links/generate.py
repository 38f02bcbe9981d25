#!/usr/bin/env python3
"""Writes the hostile share-link corpus (one link per *.link file) and the
frozen valid v1 vector (../share_vectors/v1_tiny.link), straight from the
format's description in src/codec/v1.rs and envelope.rs, independently of
the Rust encoder. Run it only to add cases: the committed files are the
test vectors (tests/codec_hostile.rs), and expected.txt is hand-written.
"""
import base64, math, os, struct, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ORIGIN = "https://example.org/stylefilter/"


def b64(data):
    return base64.urlsafe_b64encode(data).decode().rstrip("=")


def deflate(body):
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    return c.compress(body) + c.flush()


def varint(v):
    out = bytearray()
    while True:
        low = v & 0x7F
        v >>= 7
        if v == 0:
            out.append(low)
            return bytes(out)
        out.append(low | 0x80)


def s(text):
    raw = text.encode() if isinstance(text, str) else text
    return varint(len(raw)) + raw


def f64(v):
    return struct.pack("<d", v)


def qvec_exact(values):
    return varint(len(values)) + bytes([64]) + b"".join(f64(v) for v in values)


def qmat_exact(columns, rows):
    return (varint(rows) + varint(len(columns)) + varint(rows) + bytes([64])
            + b"".join(f64(v) for col in columns for v in col))


def body(attribute="elderish", root="Hips", joints=("Spine", "Head"),
         flags=1, up=(0.0, 1.0, 0.0), step=0.8, alpha=1.0, preset="unified",
         clips=(("walk_normal_001.bvh", "neutral"), ("walk_old_001.bvh", "styled:elderish")),
         joint_count=None, model_dim=None, rows=6, params=(-2.0, -5.0, 0.0, -1.0),
         inputs=None, extra=b"", params_block=None, rows_claim=None):
    dim = 3 * (len(joints) + (flags & 1))
    out = s(attribute) + s(root)
    out += varint(len(joints) if joint_count is None else joint_count)
    out += b"".join(s(j) for j in joints)
    out += bytes([flags]) + b"".join(f64(v) for v in up) + f64(step) + f64(alpha)
    out += s(preset) + varint(len(clips))
    out += b"".join(s(n) + s(r) for n, r in clips)
    out += varint(0)  # no reference rotations
    out += varint(dim if model_dim is None else model_dim)
    out += qvec_exact([0.01 * d for d in range(dim)])
    out += varint(1)  # one part: every dim in and out, tied widths, shared
    ins = list(range(dim)) if inputs is None else inputs
    out += varint(len(ins)) + b"".join(varint(d) for d in ins)
    out += varint(dim) + b"".join(varint(d) for d in range(dim))
    out += bytes([1, 1])
    out += varint(rows if rows_claim is None else rows_claim)
    poses = [[0.3 * math.sin(2 * math.pi * t / rows + c) for t in range(rows)] for c in range(dim)]
    deltas = [[0.05 * math.cos(2 * math.pi * t / rows + c) for t in range(rows)] for c in range(dim)]
    out += qmat_exact(poses, rows) + qmat_exact(deltas, rows)
    out += params_block if params_block is not None else qvec_exact(list(params))
    return out + extra


def link(payload):
    return ORIGIN + "#f=" + payload


def sealed(b, magic=b"SFf", version=1):
    return b64(magic + bytes([version]) + deflate(b))


def recipe(base, path):
    r = s("elderish") + bytes([1]) + varint(0) + s(base) + varint(2)
    r += s(path) + s("walk") + bytes([0]) + s("dataset-1_walk_old_001.bvh") + s("walk") + bytes([1])
    return ORIGIN + "#r=" + sealed(r, magic=b"SFr")


valid = sealed(body())
cases = {
    "01_not_base64": link("U0ZmAQ$$$"),
    "02_padding": link("U0ZmAQ=="),
    "03_wrong_magic": link(sealed(body(), magic=b"GIF")),
    "04_future_version": link(sealed(body(), version=9)),
    "05_version_zero": link(sealed(body(), version=0)),
    "06_header_only": link(b64(b"SFf")),
    "07_truncated_deflate": link(valid[: len(valid) // 8 * 4]),
    "08_deflate_bomb": link(b64(b"SFf\x01" + deflate(bytes(4 * 1024 * 1024)))),
    "09_oversized_text": link("A" * (600 * 1024)),
    "10_garbage_deflate": link(b64(b"SFf\x01" + bytes([0xFF, 0xEE, 0xDD, 0xCC] * 8))),
    "11_trailing_bytes": link(sealed(body(extra=b"\x00\x01"))),
    "12_html_label": link(sealed(body(attribute="<img src=x onerror=alert(1)>"))),
    "13_empty_joint_name": link(sealed(body(joints=("Spine", "")))),
    "14_duplicate_joints": link(sealed(body(joints=("Spine", "Spine")))),
    "15_huge_joint_count": link(sealed(body(joint_count=10**12))),
    "16_dims_do_not_match": link(sealed(body(model_dim=12))),
    "17_nan_step_ratio": link(sealed(body(step=float("nan")))),
    "18_absurd_step_ratio": link(sealed(body(step=1e30))),
    "19_nan_hyperparameter": link(sealed(body(params=(-2.0, float("nan"), 0.0, -1.0)))),
    "20_absurd_log_width": link(sealed(body(params=(-2.0, -5.0, 1e6, -1.0)))),
    "21_huge_row_count": link(sealed(body(rows_claim=10**9))),
    "22_bad_quantiser_bits": link(sealed(body(params_block=varint(4) + bytes([40]) + bytes(8)))),
    "23_input_dim_out_of_range": link(sealed(body(inputs=[0, 1, 2, 3, 4, 5, 6, 7, 99]))),
    "24_control_char_joint": link(sealed(body(joints=("Spine", "He\x07ad")))),
    "25_joint_named_as_root": link(sealed(body(joints=("Hips", "Head")))),
    "26_unknown_flags": link(sealed(body(flags=0x81))),
    "27_infinite_up_axis": link(sealed(body(up=(0.0, float("inf"), 0.0)))),
    "28_no_fragment": ORIGIN + "?f=abc",
    "29_recipe_javascript_base": recipe("javascript:alert(1)//", "a.bvh"),
    "30_recipe_path_traversal": recipe("https://example.org/dataset/", "../../secret.bvh"),
    "31_recipe_sealed_as_filter": link(sealed(b"\x00", magic=b"SFr")),
    "32_absurd_log_noise": link(
        sealed(body(params=(-2.0, -700.0, 0.0, -1.0)))),
}
for name, text in cases.items():
    with open(os.path.join(HERE, name + ".link"), "w") as f:
        f.write(text + "\n")
with open(os.path.join(HERE, "..", "share_vectors", "v1_tiny.link"), "w") as f:
    f.write(link(valid) + "\n")
print(len(cases), "hostile links; valid vector", len(link(valid)), "bytes")
