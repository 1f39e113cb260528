"""Reading PFM images (pmlab render --out X.pfm) and writing PNGs of them."""
import numpy as np


def read_pfm(path):
    """The image as a float32 array (height, width, 3), top row first."""
    with open(path, "rb") as f:
        kind = f.readline().strip()
        if kind not in (b"PF", b"Pf"):
            raise ValueError(f"{path}: not a PFM file")
        width, height = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        dtype = "<f4" if scale < 0 else ">f4"
        channels = 3 if kind == b"PF" else 1
        data = np.fromfile(f, dtype=dtype, count=width * height * channels)
    image = data.reshape(height, width, channels)[::-1]  # PFM stores the bottom row first
    return np.repeat(image, 3, axis=2) if channels == 1 else image


def srgb(linear):
    """8-bit sRGB of linear values in [0, 1] (clamped)."""
    c = np.clip(linear, 0, 1)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return (s * 255 + 0.5).astype(np.uint8)
