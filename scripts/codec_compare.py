#!/usr/bin/env python3
"""Side by side: sphc against a downsampled equirect map stored with an image codec (issue 8).

For every input map and byte budget, each image codec (AVIF 12/10/8-bit, JPEG XL, WebP, JPEG from
the Debian tools) gets its best resolution, quality and HDR transfer whose file fits the budget;
its decoded image is measured by `sphc metrics REFERENCE DECODED` (bilinear sampling of the
decoded equirect at the reference's pixel centres). sphc encodes the same maps at the same
budgets (`-m auto --max-bytes B` and a few fixed families). The tables hold the geometric mean
of RMSE over the maps of each set (survey Sec. 6.1). The protocol is described in docs/codecs.md.

python3 standard library only; needs oiiotool, sphc and the codec tools on PATH (see
scripts/codec_compare.sh, which installs them).
"""

import argparse
import array
import concurrent.futures
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_DATA = os.path.join(os.path.dirname(REPO), "shared", "data")
if not os.path.isdir(DEFAULT_DATA):
    DEFAULT_DATA = "/work/shared/data"

DEFAULT_BUDGETS = [64, 256, 1024, 4096, 16384]
# Equirect widths of the coarse pass (height = width / 2), refined by 3/4 and 3/2 around each
# budget's best unless --quick. Beyond 1024 no budget up to 16 KB pays off.
DEFAULT_WIDTHS = [8, 16, 32, 64, 128, 256, 512, 1024]
# sphc rows by default: fixed families. `auto` (-m auto --max-bytes B) is opt-in: it fits every
# family at the budget, 163 s of CPU for one 512x256 map at 16 KB (mix alone 103 s), more than
# the whole codec search; `mix` is left out for the same reason (srbf, the fixed-centre vMF
# mixture, stands for the lobe models).
DEFAULT_SPHC = [
    "sh",
    "cube --precision f16",
    "wavelet2d:map=octa,basis=cdf97",
    "srbf:kernel=vmf",
]
# Side information of an HDR map stored through a transfer curve: the transfer's id (1 byte)
# and the scale m (the largest value of the stored image, float32). An LDR map is stored as is.
HDR_SIDE_BYTES = 5

LOG = threading.Lock()
T0 = time.time()


def say(msg):
    with LOG:
        print(f"[{time.time() - T0:7.1f}s] {msg}", file=sys.stderr, flush=True)


class ToolError(Exception):
    pass


TOOL_TIME = {}  # tool (with sphc's subcommand) -> [runs, wall seconds]


def run(cmd, timeout=600):
    """Runs a command; raises ToolError with its stderr when it fails."""
    t = time.time()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise ToolError(f"{cmd[0]}: timed out after {timeout} s")
    except OSError as e:
        raise ToolError(f"{cmd[0]}: {e}")
    finally:
        key = os.path.basename(cmd[0]) + (" " + cmd[1] if os.path.basename(cmd[0]) == "sphc" else "")
        with LOG:
            entry = TOOL_TIME.setdefault(key, [0, 0.0])
            entry[0] += 1
            entry[1] += time.time() - t
    if p.returncode != 0:
        err = (p.stderr or p.stdout).decode(errors="replace").strip().splitlines()
        raise ToolError(f"{' '.join(cmd[:2])}...: exit {p.returncode}: {' | '.join(err[-3:])}")
    return p.stdout.decode(errors="replace")


# ---------------------------------------------------------------------------------------------
# Pixels. oiiotool does every resize and format conversion; Python only reads its uncompressed
# float TIFFs, applies the transfer curves, and writes plain PNG/PNM/PFM files.

class Image:
    """Interleaved float pixels, top row first."""

    def __init__(self, width, height, channels, data):
        self.width, self.height, self.channels, self.data = width, height, channels, data


def read_float_tiff(path):
    """Reads the little-endian, uncompressed, chunky float32 TIFF that oiiotool writes with
    `-d float --compression none` (strips; tiles are not used by oiiotool for this)."""
    b = open(path, "rb").read()
    if b[:4] != b"II*\x00":
        raise ToolError(f"{path}: not a little-endian TIFF")
    (ifd,) = struct.unpack_from("<I", b, 4)
    (n,) = struct.unpack_from("<H", b, ifd)
    sizes = {1: 1, 2: 1, 3: 2, 4: 4, 5: 8, 16: 8}
    tags = {}
    for i in range(n):
        tag, typ, count, value = struct.unpack_from("<HHII", b, ifd + 2 + 12 * i)
        fmt = {3: "H", 4: "I"}.get(typ)
        if fmt is None:
            continue
        if sizes[typ] * count <= 4:
            vals = struct.unpack_from("<" + fmt * count, b, ifd + 2 + 12 * i + 8)
        else:
            vals = struct.unpack_from("<" + fmt * count, b, value)
        tags[tag] = list(vals)
    width, height = tags[256][0], tags[257][0]
    channels = tags.get(277, [1])[0]
    if tags.get(259, [1])[0] != 1 or set(tags.get(258, [32])) != {32} or tags.get(339, [3])[0] != 3:
        raise ToolError(f"{path}: expected uncompressed float32 samples")
    if tags.get(284, [1])[0] != 1:
        raise ToolError(f"{path}: expected interleaved samples")
    raw = bytearray()
    for off, cnt in zip(tags[273], tags[279]):
        raw += b[off:off + cnt]
    data = array.array("f")
    data.frombytes(bytes(raw[: width * height * channels * 4]))
    if sys.byteorder != "little":
        data.byteswap()
    return Image(width, height, channels, data)


def read_pnm(path):
    """Reads the PPM/PGM (8 or 16 bit) and PFM files the decoders write, as floats (integers
    divided by maxval, like oiiotool)."""
    b = open(path, "rb").read()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval (PFM: scale and byte order)
        while b[pos:pos + 1].isspace():
            pos += 1
        if b[pos:pos + 1] == b"#":
            pos = b.index(b"\n", pos)
            continue
        end = pos
        while not b[end:end + 1].isspace():
            end += 1
        fields.append(b[pos:end].decode())
        pos = end
    pos += 1  # the single whitespace byte before the samples
    magic, width, height = fields[0], int(fields[1]), int(fields[2])
    channels = 3 if magic in ("P6", "PF") else 1
    n = width * height * channels
    if magic in ("PF", "Pf"):
        rows = array.array("f")
        rows.frombytes(b[pos:pos + 4 * n])
        if (float(fields[3]) < 0) != (sys.byteorder == "little"):
            rows.byteswap()
        stride = width * channels
        data = array.array("f")
        for y in range(height - 1, -1, -1):  # PFM rows run bottom to top
            data.extend(rows[y * stride:(y + 1) * stride])
        return Image(width, height, channels, data)
    if magic not in ("P5", "P6"):
        raise ToolError(f"{path}: unsupported PNM type {magic}")
    maxval = int(fields[3])
    ints = array.array("B" if maxval < 256 else "H")
    ints.frombytes(b[pos:pos + n * ints.itemsize])
    if ints.itemsize == 2 and sys.byteorder == "little":
        ints.byteswap()
    return Image(width, height, channels, array.array("f", [v / maxval for v in ints]))


def oiio_to_float(src, dst_tiff, resize=None, channels=None, extra=()):
    cmd = ["oiiotool", src]
    if channels is not None:
        cmd += ["--ch", ",".join(channels)]
    cmd += list(extra)
    if resize:
        cmd += ["--resize", f"{resize[0]}x{resize[1]}"]
    cmd += ["-d", "float", "--compression", "none", "-o", dst_tiff]
    run(cmd)
    return read_float_tiff(dst_tiff)


def with_channels(img, channels):
    """Grey to RGB by repetition, or the first `channels` channels."""
    c = img.channels
    if c == 1:
        data = array.array("f", [v for v in img.data for _ in range(channels)])
    else:
        data = array.array("f", [img.data[i * c + k] for i in range(img.width * img.height) for k in range(channels)])
    return Image(img.width, img.height, channels, data)


def write_pfm(path, img):
    """PFM rows run bottom to top; little-endian is signalled by a negative scale."""
    assert img.channels in (1, 3)
    with open(path, "wb") as f:
        f.write(b"PF\n" if img.channels == 3 else b"Pf\n")
        f.write(f"{img.width} {img.height}\n-1.0\n".encode())
        row = img.width * img.channels
        for y in range(img.height - 1, -1, -1):
            chunk = img.data[y * row:(y + 1) * row]
            if sys.byteorder != "little":
                chunk = array.array("f", chunk)
                chunk.byteswap()
            f.write(chunk.tobytes())


def write_png(path, width, height, channels, bits, ints):
    """A PNG with IHDR, IDAT and IEND only (no gamma or ICC chunk a codec could act on)."""
    colour = {1: 0, 3: 2}[channels]
    arr = array.array("B" if bits == 8 else "H", ints)
    if bits == 16 and sys.byteorder == "little":
        arr.byteswap()  # PNG samples are big-endian
    raw = arr.tobytes()
    stride = width * channels * bits // 8
    rows = b"".join(b"\x00" + raw[y * stride:(y + 1) * stride] for y in range(height))

    def chunk(kind, payload):
        c = kind + payload
        return struct.pack(">I", len(payload)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bits, colour, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(rows, 1)))
        f.write(chunk(b"IEND", b""))


def write_pnm(path, width, height, channels, bits, ints):
    assert bits == 8, "8-bit PNM only (cjpeg's input)"
    with open(path, "wb") as f:
        f.write(f"{'P6' if channels == 3 else 'P5'}\n{width} {height}\n255\n".encode())
        f.write(array.array("B", ints).tobytes())


# ---------------------------------------------------------------------------------------------
# Transfer curves: linear values in [0, m] <-> code values in [0, 1]. m is the largest value of
# the image being stored; negatives are clamped to 0 before the forward curve.

PQ_M1, PQ_M2 = 2610 / 16384, 2523 / 4096 * 128
PQ_C1, PQ_C2, PQ_C3 = 3424 / 4096, 2413 / 4096 * 32, 2392 / 4096 * 32
LOG_KNEE = 2.0 ** -16  # log curve: y = log(1 + x/k) / log(1 + m/k), k = m * LOG_KNEE


def _pq(l):
    p = l ** PQ_M1
    return ((PQ_C1 + PQ_C2 * p) / (1 + PQ_C3 * p)) ** PQ_M2


def _pq_inv(e):
    p = e ** (1 / PQ_M2)
    return (max(p - PQ_C1, 0.0) / (PQ_C2 - PQ_C3 * p)) ** (1 / PQ_M1)


TRANSFERS = {
    # name: (forward y(u), inverse u(y)) on u = x / m in [0, 1]
    "linear": (lambda u: u, lambda y: y),
    "gamma2": (math.sqrt, lambda y: y * y),
    "gamma4": (lambda u: math.sqrt(math.sqrt(u)), lambda y: (y * y) * (y * y)),
    "log": (lambda u: math.log1p(u / LOG_KNEE) / math.log1p(1 / LOG_KNEE),
            lambda y: math.expm1(y * math.log1p(1 / LOG_KNEE)) * LOG_KNEE),
    "pq": (_pq, _pq_inv),
}
# HDR transfers searched by default, by the codec's input depth. A pilot on pmndrs-apartment
# (docs/codecs.md): linear won at every budget for AVIF 12-bit and JPEG XL (then gamma2, gamma4,
# log, pq); for WebP linear won at 256 B and gamma2 at 4 KB.
DEFAULT_TRANSFERS = {16: ["linear"], 8: ["linear", "gamma2"]}


def encode_codes(img, transfer, scale, bits):
    """Quantized code values of the image under a transfer (None: LDR, stored as is)."""
    top = (1 << bits) - 1
    if transfer is None:
        return [min(top, max(0, int(v * top + 0.5))) for v in img.data]
    fwd = TRANSFERS[transfer][0]
    inv_m = 1.0 / scale
    return [int(fwd(min(1.0, v * inv_m)) * top + 0.5) if v > 0 else 0 for v in img.data]


def decode_codes(img, transfer, scale):
    """Linear values from the decoded image, whose floats are code values in [0, 1]."""
    if transfer is None:
        return img
    inv = TRANSFERS[transfer][1]
    data = array.array("f", [inv(min(1.0, max(0.0, y))) * scale for y in img.data])
    return Image(img.width, img.height, img.channels, data)


# ---------------------------------------------------------------------------------------------
# Codecs. Each maps a quality index 0..steps-1 (file size growing with the index) to its tool's
# setting, and names the file its encoder reads and its decoder writes.

class Codec:
    def __init__(self, name, bits, input_ext, steps, setting, encode, decode, output_ext, float_input=False):
        self.name, self.bits, self.input_ext, self.steps = name, bits, input_ext, steps
        self.setting, self.encode_cmd, self.decode_cmd, self.output_ext = setting, encode, decode, output_ext
        self.float_input = float_input


def _avif(depth, yuv):
    def enc(src, dst, q, channels):
        qz = 63 - q
        return ["avifenc", "-j", "1", "-s", "6", "-d", str(depth), "-y", "400" if channels == 1 else yuv,
                "--ignore-icc", "--ignore-exif", "--ignore-xmp", "--min", str(qz), "--max", str(qz),
                src, dst]

    def dec(src, dst):
        return ["avifdec", "-j", "1", "-d", "8" if depth == 8 else "16", src, dst]

    return Codec(f"avif{depth}" + ("" if yuv == "444" else f"-{yuv}"), 8 if depth == 8 else 16, "png", 64,
                 lambda q: f"quantizer {63 - q}", enc, dec, "png")


JXL_STEPS = 48


def _jxl_distance(q):
    # Butteraugli distance, log-spaced from 25 (smallest files) to 0.05.
    return 25.0 * (0.05 / 25.0) ** (q / (JXL_STEPS - 1))


def _jxl(float_input):
    def enc(src, dst, q, channels):
        return ["cjxl", src, dst, "-d", f"{_jxl_distance(q):.4g}", "-e", "7", "--num_threads=0", "--quiet"]

    def dec(src, dst):
        cmd = ["djxl", src, dst, "--num_threads=0", "--quiet"]
        return cmd if float_input else cmd + ["--bits_per_sample=16"]

    return Codec("jxl-float" if float_input else "jxl", 16, "pfm" if float_input else "png", JXL_STEPS,
                 lambda q: f"distance {_jxl_distance(q):.4g}", enc, dec, "pfm" if float_input else "ppm",
                 float_input=float_input)


def _webp():
    def enc(src, dst, q, channels):
        return ["cwebp", "-quiet", "-m", "6", "-q", str(q), src, "-o", dst]

    def dec(src, dst):
        return ["dwebp", "-quiet", src, "-ppm", "-o", dst]

    return Codec("webp", 8, "png", 101, lambda q: f"quality {q}", enc, dec, "ppm")


def _jpeg():
    def enc(src, dst, q, channels):
        return ["cjpeg", "-quality", str(q + 1), "-optimize", "-outfile", dst, src]

    def dec(src, dst):
        return ["djpeg", "-outfile", dst, src]

    return Codec("jpeg", 8, "ppm", 100, lambda q: f"quality {q + 1}", enc, dec, "ppm")


CODECS = {c.name: c for c in [_avif(12, "444"), _avif(10, "444"), _avif(8, "444"), _avif(8, "420"),
                              _jxl(False), _jxl(True), _webp(), _jpeg()]}
# avif10, avif8-420 and jxl-float are within 2 % of avif12, avif8 and jxl in the pilot (docs/codecs.md).
DEFAULT_CODECS = ["avif12", "avif8", "jxl", "webp", "jpeg"]
CODEC_LABEL = {"avif12": "AVIF 12-bit", "avif10": "AVIF 10-bit", "avif8": "AVIF 8-bit",
               "avif8-420": "AVIF 8-bit 4:2:0", "jxl": "JPEG XL", "jxl-float": "JPEG XL (float input)",
               "webp": "WebP", "jpeg": "JPEG"}
CODEC_TOOLS = {"avif": ["avifenc", "avifdec"], "jxl": ["cjxl", "djxl"], "webp": ["cwebp", "dwebp"],
               "jpeg": ["cjpeg", "djpeg"]}


# ---------------------------------------------------------------------------------------------
# Maps

class Map:
    def __init__(self, path, dataset):
        self.path = path  # the reference given to sphc
        self.dataset = dataset
        self.name = os.path.basename(path.rstrip("/"))
        self.equirect = None  # float TIFF of the whole map as an equirect
        self.proxy = None  # a smaller copy in the same layout, the search's reference
        self.proxy_width = 0  # the equirect width of about the proxy's resolution
        self.width = self.height = self.channels = 0
        self.hdr = False


def list_maps(data_dir, sets):
    maps = []
    for s in sets:
        folder = os.path.join(data_dir, s)
        if not os.path.isdir(folder):
            raise SystemExit(f"codec_compare: no data set {folder}")
        for entry in sorted(os.listdir(folder)):
            p = os.path.join(folder, entry)
            if os.path.isdir(p) or entry.lower().endswith((".exr", ".hdr", ".pfm", ".png", ".jpg", ".jpeg", ".tif", ".tiff")):
                maps.append(Map(p, s))
    return maps


def spread(items, n):
    """n items evenly spread over the sorted list (deterministic), or all of them."""
    if n <= 0 or n >= len(items):
        return items
    return [items[(2 * i + 1) * len(items) // (2 * n)] for i in range(n)]


def prepare_map(m, sphc, work):
    """Finds or makes the full-resolution equirect of the map as a float TIFF."""
    os.makedirs(work, exist_ok=True)
    eq = os.path.join(work, "equirect.tif")
    src = m.path
    is_equirect = not os.path.isdir(m.path) and is_equirect_file(m.path)
    if not is_equirect:
        # A cube map: its own bilinear interpolation sampled on an equirect grid, through sphc's
        # cube model at the faces' resolution (the area fit of a same-size grid copies the texels).
        face = face_size(m.path)
        blob = os.path.join(work, "faces.sphc")
        run([sphc, "encode", m.path, "-m", f"cube:size={face},fit=area", "-b", str(64 * face * face * 6 * 4),
             "--no-metrics", "-q", "-o", blob])
        src = os.path.join(work, "equirect.exr")
        run([sphc, "decode", blob, "--layout", "equirect", "--size", str(min(2 * face, 1024)), "-q", "-o", src])
    img = oiio_to_float(src, eq, channels=None)
    if img.channels == 4 or img.channels == 2:
        img = oiio_to_float(src, eq, channels=["0", "1", "2"] if img.channels == 4 else ["0"])
    m.equirect = eq
    m.width, m.height, m.channels = img.width, img.height, img.channels
    m.hdr = max(img.data) > 1.0
    m.proxy = make_proxy(m.path, work)
    m.proxy_width = PROXY_EQUIRECT_WIDTH if is_equirect else 4 * PROXY_FACE
    return img


PROXY_EQUIRECT_WIDTH = 512  # the search's reference: equirect maps at most this wide,
PROXY_FACE = 128            # cube maps with faces at most this large


def make_proxy(path, work):
    """A reduced copy of the reference in its own layout. sphc metrics costs about 2 us of CPU
    per reference pixel (the spherical SSIM's 32 taps), 13 s for a 1024^2 cube map, so the
    search ranks its candidates against this copy and only each codec's finalists per budget are
    measured against the reference itself. The copy is point-sampled (`--resample`: bilinear at
    its pixel centres, no prefilter), so its RMSE estimates the reference's over a subset of the
    directions; a prefiltered copy was not comparable with a decoded image sampled at the same
    centres (a 1024-wide AVIF of blender-studio: 0.225 against a filtered 512-wide copy, 0.0129
    against the map; a 512-wide one 0.098 and 0.766)."""
    out = os.path.join(work, "proxy")
    os.makedirs(out, exist_ok=True)
    if os.path.isdir(path):
        faces = [f for f in sorted(os.listdir(path)) if f.lower().endswith(
            (".exr", ".hdr", ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".pfm", ".webp"))]
        n = face_size(path)
        if n <= PROXY_FACE:
            return path
        for f in faces:
            run(["oiiotool", os.path.join(path, f), "--resample", f"{PROXY_FACE}x{PROXY_FACE}", "-d", "float",
                 "-o", os.path.join(out, os.path.splitext(f)[0] + ".exr")])
        return out
    w, h = image_size(path)
    limit = PROXY_EQUIRECT_WIDTH if w == 2 * h else 4 * PROXY_FACE if w > h else 3 * PROXY_FACE
    if max(w, h) <= limit:
        return path
    f = limit / max(w, h)
    dst = os.path.join(out, os.path.splitext(os.path.basename(path))[0] + ".exr")
    run(["oiiotool", path, "--resample", f"{round(w * f)}x{round(h * f)}", "-d", "float", "-o", dst])
    return dst


def image_size(path):
    out = run(["oiiotool", "--info", path])
    try:
        dims = out.split(":", 1)[1].split(",")[0].split("x")
        return int(dims[0]), int(dims[1])
    except (IndexError, ValueError):
        raise ToolError(f"{path}: cannot read its size from oiiotool --info")


def is_equirect_file(path):
    w, h = image_size(path)
    return w == 2 * h


def face_size(path):
    """The face size of a cube map: a folder of faces, or a cross or strip file."""
    if not os.path.isdir(path):
        w, h = image_size(path)
        return min(w, h) if max(w, h) == 6 * min(w, h) else max(w, h) // 4
    for f in sorted(os.listdir(path)):
        if f.lower().endswith((".exr", ".hdr", ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".pfm", ".webp")):
            return image_size(os.path.join(path, f))[0]
    raise ToolError(f"{path}: no face images")


# ---------------------------------------------------------------------------------------------
# Measurement

def sphc_metrics(sphc, reference, test):
    out = run([sphc, "metrics", reference, test, "--json", "--threads", "1"])
    j = json.loads(out)
    return {"rmse": j["rmse"], "rmse_sa": j["rmse_sa"], "ssim": j["ssim"]}


class CodecSearch:
    """The search of one codec on one map: for each transfer and width, the quality index whose
    file fits each budget by bisection (sizes cached), then the RMSE of the decoded file."""

    def __init__(self, m, codec, transfers, widths, refine, budgets, sphc, work):
        # Budgets are searched independently; sizes and measurements are shared between them.
        self.m, self.codec, self.transfers, self.widths, self.budgets = m, codec, transfers, widths, budgets
        self.refine = refine
        self.sphc, self.work = sphc, work
        self.rows = []
        self.side = HDR_SIDE_BYTES if m.hdr else 0

    def stored_input(self, transfer, width):
        """Writes the codec's input at this width; returns its path and the scale m."""
        d = os.path.join(self.work, f"{transfer or 'ldr'}-{width}")
        os.makedirs(d, exist_ok=True)
        height = max(1, width // 2)
        img = oiio_to_float(self.m.equirect, os.path.join(d, "resized.tif"), resize=(width, height))
        if self.codec.float_input:
            scale = max(max(img.data), 1e-30) if transfer == "linear" else 1.0
            data = array.array("f", [max(0.0, v) / scale for v in img.data])
            path = os.path.join(d, "input.pfm")
            write_pfm(path, Image(img.width, img.height, img.channels, data))
            return path, scale
        scale = max(max(img.data), 1e-30) if transfer else 1.0
        codes = encode_codes(img, transfer, scale, self.codec.bits)
        path = os.path.join(d, f"input{self.codec.bits}.{self.codec.input_ext}")
        writer = write_png if self.codec.input_ext == "png" else write_pnm
        writer(path, img.width, img.height, img.channels, self.codec.bits, codes)
        return path, scale

    def run(self):
        for transfer in self.transfers:
            self.tried = {}  # width -> (input path, scale, sizes by quality, measurements by quality)
            best = {}  # budget -> best row so far
            # Coarse pass, widths from the largest down: a budget's first fitting width is usually
            # its best or next to it; its search ends after two widths in a row that did worse.
            worse = {b: 0 for b in self.budgets}
            for width in sorted((w for w in self.widths if w <= self.m.width), reverse=True):
                live = [b for b in self.budgets if worse[b] < 2]
                if not live:
                    break
                for b, row in self.try_width(transfer, width, live).items():
                    if b not in best or row["proxy_rmse"] < best[b]["proxy_rmse"]:
                        best[b], worse[b] = row, 0
                    else:
                        worse[b] += 1
            # Refinement: the widths 3/4 and 3/2 of each budget's best.
            if self.refine:
                for b in self.budgets:
                    if b not in best:
                        continue
                    w0 = best[b]["width"]
                    for width in (2 * round(w0 * 0.375), 2 * round(w0 * 0.75)):
                        if width < 4 or width > self.m.width:
                            continue
                        row = self.try_width(transfer, width, [b]).get(b)
                        if row and row["proxy_rmse"] < best[b]["proxy_rmse"]:
                            best[b] = row
            say(f"  {self.m.dataset}/{self.m.name} {self.codec.name} {transfer or ''}: search rmse " + ", ".join(
                f"{b} B {best[b]['proxy_rmse']:.4g} ({best[b]['width']}w)" for b in self.budgets if b in best))
        return self.finish()

    def try_width(self, transfer, width, budgets):
        """For each budget, the file of largest quality that fits at this width, measured against
        the proxy; returns {budget: row} for the budgets that fit."""
        c = self.codec
        if width not in self.tried:
            try:
                src, scale = self.stored_input(transfer, width)
            except ToolError as e:
                say(f"  {self.m.name} {c.name} {transfer} w{width}: input failed: {e}")
                src, scale = None, None
            self.tried[width] = (src, scale, {}, {})
        src, scale, sizes, measured = self.tried[width]
        if src is None:
            return {}

        def size(q):
            if q not in sizes:
                dst = os.path.join(os.path.dirname(src), f"{c.name}-q{q}.bin")
                run(c.encode_cmd(src, dst, q, self.m.channels))
                sizes[q] = os.path.getsize(dst)
            return sizes[q]

        rows = {}
        for b in budgets:
            try:
                q = self.largest_fitting(size, b - self.side)
            except ToolError as e:
                say(f"  {self.m.name} {c.name} {transfer} w{width} {b} B: encode failed: {e}")
                continue
            if q is None:
                continue  # even the lowest quality is over the budget
            if q not in measured:
                try:
                    out = self.decoded(src, q, transfer, scale)
                    measured[q] = {"decoded": out, **{"proxy_" + k: v for k, v in
                                                     sphc_metrics(self.sphc, self.m.proxy, out).items()}}
                except (ToolError, ValueError, KeyError) as e:
                    say(f"  {self.m.name} {c.name} {transfer} w{width} q{q}: decode/measure failed: {e}")
                    measured[q] = None
            if measured[q] is None:
                continue
            row = {"map": self.m.name, "dataset": self.m.dataset, "codec": c.name,
                   "transfer": transfer or "none", "width": width, "height": max(1, width // 2),
                   "setting": c.setting(q), "budget": b, "file_bytes": sizes[q],
                   "side_bytes": self.side, "bytes": sizes[q] + self.side, **measured[q]}
            self.rows.append(row)
            rows[b] = row
        return rows

    def finish(self):
        """Measures each budget's finalists against the reference itself and keeps the best: the
        proxy's best candidate, and where that is at least half the proxy's width (whose finer
        detail the proxy cannot see), the proxy's best at each of the next two larger widths."""
        by_budget = {}
        for r in self.rows:
            by_budget.setdefault(r["budget"], []).append(r)
        full = {}
        for b, rows in sorted(by_budget.items()):
            best = min(rows, key=lambda r: r["proxy_rmse"])
            finalists = [best]
            if self.m.proxy != self.m.path and 2 * best["width"] >= self.m.proxy_width:
                for w in sorted({r["width"] for r in rows if r["width"] > best["width"]})[:2]:
                    finalists.append(min((r for r in rows if r["width"] == w), key=lambda r: r["proxy_rmse"]))
            for r in finalists:
                if r["decoded"] not in full:
                    try:
                        full[r["decoded"]] = sphc_metrics(self.sphc, self.m.path, r["decoded"])
                    except (ToolError, ValueError, KeyError) as e:
                        say(f"  {self.m.name} {self.codec.name} {b} B: measuring failed: {e}")
                        full[r["decoded"]] = None
                if full[r["decoded"]] is not None:
                    r.update(full[r["decoded"]])
                    r["finalist"] = True
            measured = [r for r in finalists if r.get("finalist")]
            if measured:
                min(measured, key=lambda r: r["rmse"])["chosen"] = True
        for r in self.rows:
            r["decoded"] = os.path.relpath(r["decoded"], self.work)
        return self.rows

    def largest_fitting(self, size, limit):
        """The largest quality index whose file is <= limit (sizes grow with the index; where the
        codec is not monotone, the search returns a fitting index next to a non-fitting one).
        Steps alternate between interpolation of log(size) and halving the bracket."""
        lo, hi = 0, self.codec.steps - 1
        if limit <= 0 or size(lo) > limit:
            return None
        if size(hi) <= limit:
            return hi
        step = 0
        while hi - lo > 1:  # size(lo) fits, size(hi) does not
            if step % 2 == 0:
                a, b = math.log(size(lo)), math.log(size(hi))
                t = (math.log(limit) - a) / (b - a) if b > a else 0.5
                mid = min(hi - 1, max(lo + 1, lo + round(t * (hi - lo))))
            else:
                mid = (lo + hi) // 2
            step += 1
            if size(mid) <= limit:
                lo = mid
            else:
                hi = mid
        return lo

    def decoded(self, src, q, transfer, scale):
        """Decodes the file of quality q; returns the linear float image's path."""
        c = self.codec
        d = os.path.dirname(src)
        enc = os.path.join(d, f"{c.name}-q{q}.bin")
        dec = os.path.join(d, f"{c.name}-q{q}-dec.{c.output_ext}")
        run(c.decode_cmd(enc, dec))
        if c.output_ext == "png":
            img = oiio_to_float(dec, os.path.join(d, f"{c.name}-q{q}-dec.tif"))
        else:
            img = read_pnm(dec)
        if img.channels != self.m.channels:
            img = with_channels(img, self.m.channels)
        if c.float_input:
            lin = Image(img.width, img.height, img.channels,
                        array.array("f", [max(0.0, v) * scale for v in img.data]))
        else:
            lin = decode_codes(img, transfer, scale)
        out = os.path.join(d, f"{c.name}-q{q}-linear.pfm")
        write_pfm(out, lin)
        return out


def sphc_row(m, spec, budget, sphc, work, threads):
    """One sphc encode at the budget, decoded in the input's layout and measured."""
    os.makedirs(work, exist_ok=True)
    parts = spec.split()
    model, extra = parts[0], parts[1:]
    tag = "".join(ch if ch.isalnum() else "_" for ch in spec)
    blob = os.path.join(work, f"{tag}-{budget}.sphc")
    back = os.path.join(work, f"{tag}-{budget}-decoded")
    if not os.path.isdir(m.path):
        back += ".exr"
    row = {"map": m.name, "dataset": m.dataset, "sphc": spec, "budget": budget}
    cmd = [sphc, "encode", m.path, "-m", model, "-o", blob, "-q", "--threads", str(threads)] + extra
    # Fixed models skip encode's own metrics (measured below, as for the codecs); auto needs them.
    cmd += ["--max-bytes", str(budget)] if model == "auto" else ["-b", str(budget), "--no-metrics"]
    t = time.time()
    try:
        run(cmd, timeout=1800)
        row["encode_s"] = time.time() - t
        info = json.loads(run([sphc, "info", blob, "--json"]))
        row["model"] = info.get("model")
        row["bytes"] = os.path.getsize(blob)
        run([sphc, "decode", blob, "--like", m.path, "-o", back, "-q", "--threads", str(threads)])
        row.update(sphc_metrics(sphc, m.path, back))
        row["status"] = "ok"
    except ToolError as e:
        # A budget below the model's smallest configuration is a gap, not a failure (as in sphc eval).
        row["status"] = "skipped" if "is too small for" in str(e) else "failed"
        row["error"] = str(e)
    return row


# ---------------------------------------------------------------------------------------------
# Summary

def geomean(values):
    return math.exp(sum(math.log(max(v, 1e-300)) for v in values) / len(values)) if values else None


def best_by(rows, key):
    best = {}
    for r in rows:
        k = key(r)
        if k not in best or r["rmse"] < best[k]["rmse"]:
            best[k] = r
    return best


def summarize(maps, codec_rows, sphc_rows, budgets, codecs, sphc_specs):
    """Per data set and budget: each codec's geometric mean over the maps of its best RMSE per map
    (only when it fits on every map), the best such codec, the per-map best of any codec, and the
    geometric mean of every sphc row."""
    out = []
    for ds in sorted({m.dataset for m in maps}):
        names = [m.name for m in maps if m.dataset == ds]
        chosen = [r for r in codec_rows if r["dataset"] == ds and r.get("chosen")]
        per_codec = best_by(chosen, lambda r: (r["codec"], r["budget"], r["map"]))
        any_codec = best_by(chosen, lambda r: (r["budget"], r["map"]))
        for b in budgets:
            entry = {"dataset": ds, "budget": b, "maps": len(names), "codecs": {}, "sphc": {}}
            for c in codecs:
                got = [per_codec[(c, b, n)] for n in names if (c, b, n) in per_codec]
                entry["codecs"][c] = {"maps": len(got), "rmse": geomean([r["rmse"] for r in got])
                                      if len(got) == len(names) else None,
                                      "choices": {r["map"]: f"{r['width']}x{r['height']} {r['transfer']} "
                                                  f"{r['setting']} {r['bytes']} B" for r in got}}
            full = [(v["rmse"], c) for c, v in entry["codecs"].items() if v["rmse"] is not None]
            entry["best_codec"] = min(full)[1] if full else None
            got = [any_codec[(b, n)] for n in names if (b, n) in any_codec]
            entry["any_codec_rmse"] = geomean([r["rmse"] for r in got]) if len(got) == len(names) else None
            for s in sphc_specs:
                ok = [r for r in sphc_rows if r["dataset"] == ds and r["budget"] == b and r["sphc"] == s
                      and r["status"] == "ok"]
                entry["sphc"][s] = {"maps": len(ok), "rmse": geomean([r["rmse"] for r in ok])
                                    if len(ok) == len(names) else None,
                                    "bytes": max(r["bytes"] for r in ok) if ok else None}
            # sphc's best row per map: the choice -m auto makes, over these rows only.
            best = best_by([r for r in sphc_rows if r["dataset"] == ds and r["budget"] == b and r["status"] == "ok"],
                           lambda r: r["map"])
            entry["sphc_best_rmse"] = geomean([r["rmse"] for r in best.values()]) if len(best) == len(names) else None
            entry["sphc_best_rows"] = {n: r["sphc"] for n, r in best.items()}
            out.append(entry)
    return out


def fmt(x):
    if x is None:
        return "–"
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def budget_label(b):
    return f"{b // 1024} KB" if b >= 1024 and b % 1024 == 0 else f"{b} B"


def markdown(summary, maps, codecs, sphc_specs, budgets):
    lines = []
    for ds in sorted({e["dataset"] for e in summary}):
        names = [m.name for m in maps if m.dataset == ds]
        lines.append(f"### {ds}: {len(names)} maps ({', '.join(names)})")
        lines.append("")
        head = ["budget", "best image codec", "codec RMSE", "best codec per map"] + \
            [f"sphc `{s}`" for s in sphc_specs] + (["sphc best per map", "sphc best ÷ codec"] if sphc_specs else [])
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for e in [e for e in summary if e["dataset"] == ds]:
            bc = e["best_codec"]
            cells = [budget_label(e["budget"]), CODEC_LABEL.get(bc, bc) if bc else "none fits",
                     fmt(e["codecs"][bc]["rmse"]) if bc else "–", fmt(e["any_codec_rmse"])]
            cells += [fmt(e["sphc"][s]["rmse"]) for s in sphc_specs]
            if sphc_specs:
                sb, cb = e["sphc_best_rmse"], e["codecs"][bc]["rmse"] if bc else None
                cells += [fmt(sb), f"{sb / cb:.2f}" if sb and cb else "–"]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        lines.append(f"Every codec ({ds}; geometric mean of each map's best; – where it fits no setting on some map):")
        lines.append("")
        lines.append("| codec | " + " | ".join(budget_label(b) for b in budgets) + " |")
        lines.append("|---|" + "---|" * len(budgets))
        for c in codecs:
            cells = [fmt(e["codecs"][c]["rmse"]) for e in summary if e["dataset"] == ds]
            lines.append(f"| {CODEC_LABEL.get(c, c)} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------

def find_sphc(given):
    if given:
        return given
    found = shutil.which("sphc")
    if found:
        return found
    for d in sorted(os.listdir(REPO)):
        p = os.path.join(REPO, d, "cli", "sphc")
        if d.startswith("build") and os.access(p, os.X_OK):
            return p
    raise SystemExit("codec_compare: no sphc binary (give --sphc or put it on PATH)")


def tool_versions(codecs):
    v = {}
    for cmd in (["avifenc", "--version"], ["cjxl", "--version"], ["cwebp", "-version"], ["oiiotool", "--version"]):
        try:
            v[cmd[0]] = run(cmd).strip().splitlines()[0]
        except (ToolError, IndexError):
            v[cmd[0]] = None
    return v


def sphc_commit(sphc):
    """The last commit of sphc's code (lib/, format/, cli/) in this checkout, and whether the
    working tree differs from it there; the binary itself does not say what it was built from."""
    try:
        head = run(["git", "-C", REPO, "log", "-1", "--format=%h", "--", "lib", "format", "cli"]).strip()
        dirty = run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no", "--", "lib", "format", "cli"])
        version = run([sphc, "--version"]).strip()
        return f"{head}{' (working tree has uncommitted changes there)' if dirty.strip() else ''}; {version}"
    except ToolError:
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("inputs", nargs="*", help="maps (files or folders of faces); default: --sets of --data")
    ap.add_argument("--data", default=DEFAULT_DATA, help="data folder")
    ap.add_argument("--sets", default="hdr,ldr", help="data sets (sub-folders of --data)")
    ap.add_argument("--maps-per-set", type=int, default=3,
                    help="maps per set, evenly spread over its sorted list (0 = all)")
    ap.add_argument("-b", "--budgets", default=",".join(map(str, DEFAULT_BUDGETS)), help="byte budgets")
    ap.add_argument("--codecs", default=",".join(DEFAULT_CODECS), help=f"of {','.join(CODECS)}; none: sphc rows only")
    ap.add_argument("--transfers", default=None,
                    help=f"HDR transfer curves for every codec, of {','.join(TRANSFERS)} (default: linear "
                         "for 16-bit inputs, linear,gamma2 for 8-bit ones)")
    ap.add_argument("--widths", default=None, help="equirect widths tried (height = width/2)")
    ap.add_argument("--sphc-model", action="append", dest="sphc_models",
                    help="sphc row: model spec, optionally followed by encode flags (repeatable); "
                         f"default: {'; '.join(DEFAULT_SPHC)}")
    ap.add_argument("--no-sphc", action="store_true", help="image codecs only")
    ap.add_argument("--sphc", default=None, help="sphc binary (default: PATH, then build*/cli/sphc)")
    ap.add_argument("-j", "--jobs", type=int, default=2, help="parallel tool runs")
    ap.add_argument("--quick", action="store_true", help="one map (the first), no width refinement")
    ap.add_argument("--markdown", default=None, help="write the tables here")
    ap.add_argument("--json", default=None, help="write every row and the summary here")
    ap.add_argument("--keep-temp", default=None, help="keep the temporary files in this folder")
    a = ap.parse_args()

    budgets = [int(x) for x in a.budgets.split(",") if x]
    codecs = [c for c in a.codecs.split(",") if c and c != "none"]
    for c in codecs:
        if c not in CODECS:
            raise SystemExit(f"codec_compare: unknown codec {c} (known: {', '.join(CODECS)})")
    transfers = [t for t in a.transfers.split(",") if t] if a.transfers else []
    for t in transfers:
        if t not in TRANSFERS:
            raise SystemExit(f"codec_compare: unknown transfer {t} (known: {', '.join(TRANSFERS)})")
    widths = [int(x) for x in a.widths.split(",")] if a.widths else DEFAULT_WIDTHS
    sphc_specs = [] if a.no_sphc else (a.sphc_models or DEFAULT_SPHC)
    sphc = find_sphc(a.sphc)
    for tool in ["oiiotool"] + sorted({t for c in codecs for t in CODEC_TOOLS[c.split("-")[0].rstrip("0123456789")]}):
        if not shutil.which(tool):
            raise SystemExit(f"codec_compare: {tool} not found (scripts/codec_compare.sh installs the codec tools)")

    if a.inputs:
        maps = [Map(p, os.path.basename(os.path.dirname(os.path.abspath(p.rstrip("/"))))) for p in a.inputs]
    else:
        maps = []
        for s in a.sets.split(","):
            maps += spread(list_maps(a.data, [s]), a.maps_per_set)
    if a.quick:
        maps = maps[:1]
    if not maps:
        raise SystemExit("codec_compare: no maps")

    tmp = a.keep_temp or tempfile.mkdtemp(prefix="codec_compare-")
    os.makedirs(tmp, exist_ok=True)
    say(f"{len(maps)} maps, budgets {budgets}, codecs {codecs}, transfers {transfers or DEFAULT_TRANSFERS}, "
        f"widths {widths}, "
        f"sphc {sphc_specs}, {a.jobs} jobs, temp {tmp}")
    started = time.time()
    cpu0 = os.times()

    ready = []
    for i, m in enumerate(maps):
        try:
            prepare_map(m, sphc, os.path.join(tmp, f"map{i}"))
            ready.append(m)
            say(f"{m.dataset}/{m.name}: equirect {m.width}x{m.height}, {m.channels} channels, "
                f"{'HDR' if m.hdr else 'LDR'}")
        except ToolError as e:
            say(f"{m.dataset}/{m.name}: skipped, cannot make its equirect: {e}")
    maps = ready

    codec_rows, sphc_rows, failures = [], [], []
    threads = 1 if a.jobs > 1 else 0
    jobs = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        for i, m in enumerate(maps):
            for spec in sphc_specs:
                for b in budgets:
                    jobs.append(("sphc", m, spec, b, pool.submit(
                        sphc_row, m, spec, b, sphc, os.path.join(tmp, f"map{i}", "sphc"), threads)))
            for c in codecs:
                ts = [None] if not m.hdr else ["linear"] if CODECS[c].float_input else \
                    transfers or DEFAULT_TRANSFERS[CODECS[c].bits]
                search = CodecSearch(m, CODECS[c], ts, widths, not a.quick, budgets, sphc,
                                     os.path.join(tmp, f"map{i}", c))
                jobs.append(("codec", m, c, None, pool.submit(search.run)))
        # Progress as jobs finish; the rows are kept in submission order (map, model, budget).
        done = {}
        by_future = {job[4]: k for k, job in enumerate(jobs)}
        for fut in concurrent.futures.as_completed(by_future):
            kind, m, what, b, _ = jobs[by_future[fut]]
            try:
                res = done[by_future[fut]] = fut.result()
            except Exception as e:  # a failing run is reported and skipped
                failures.append(f"{m.name} {what}: {e}")
                say(f"{m.dataset}/{m.name} {what}: FAILED: {e}")
                continue
            if kind == "sphc":
                if res["status"] == "ok":
                    say(f"{m.dataset}/{m.name} sphc {what} {b} B: {res['bytes']} B, rmse {res['rmse']:.4g} "
                        f"({res['encode_s']:.1f} s)")
                elif res["status"] == "skipped":
                    say(f"{m.dataset}/{m.name} sphc {what} {b} B: skipped (below its smallest size)")
                else:
                    failures.append(f"{m.name} sphc {what} {b}: {res['error']}")
                    say(f"{m.dataset}/{m.name} sphc {what} {b} B: failed: {res['error']}")
            else:
                best = best_by([r for r in res if r.get("chosen")], lambda r: r["budget"])
                say(f"{m.dataset}/{m.name} {what}: " + ", ".join(
                    f"{bb} B: {best[bb]['rmse']:.4g} ({best[bb]['width']}w {best[bb]['transfer']})"
                    for bb in budgets if bb in best) + f"; {len(res)} measured")
    for k in sorted(done):
        if jobs[k][0] == "sphc":
            sphc_rows.append(done[k])
        else:
            codec_rows += done[k]

    summary = summarize(maps, codec_rows, sphc_rows, budgets, codecs, sphc_specs)
    wall = time.time() - started
    cpu1 = os.times()
    cpu = (cpu1.children_user + cpu1.children_system + cpu1.user + cpu1.system) - \
          (cpu0.children_user + cpu0.children_system + cpu0.user + cpu0.system)
    load = os.getloadavg()
    md = markdown(summary, maps, codecs, sphc_specs, budgets)
    print(md)
    say(f"done in {wall:.0f} s wall, {cpu:.0f} s CPU, load {load[0]:.1f}/{load[1]:.1f}/{load[2]:.1f}; "
        f"{len(codec_rows)} codec rows, {len(sphc_rows)} sphc rows, {len(failures)} failures")
    say("tool runs (count, wall s summed over jobs): " + ", ".join(
        f"{k} {v[0]} / {v[1]:.0f} s" for k, v in sorted(TOOL_TIME.items(), key=lambda kv: -kv[1][1])))
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(md + "\n")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"options": vars(a), "sphc": sphc, "sphc_commit": sphc_commit(sphc),
                       "tools": tool_versions(codecs), "wall_s": wall, "cpu_s": cpu, "load": load,
                       "tool_time": TOOL_TIME,
                       "maps": [{"path": m.path, "dataset": m.dataset, "width": m.width, "height": m.height,
                                 "channels": m.channels, "hdr": m.hdr} for m in maps],
                       "codec_rows": codec_rows, "sphc_rows": sphc_rows, "summary": summary,
                       "failures": failures}, f, indent=1)
    if not a.keep_temp:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
