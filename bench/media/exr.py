"""EXR I/O and the error metric of the media benchmark (OpenImageIO's python module)."""
import numpy as np
import OpenImageIO as oiio


def read_rgb(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    names = list(spec.channelnames)
    px = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    px = np.asarray(px, dtype=np.float64).reshape(spec.height, spec.width, spec.nchannels)
    idx = []
    for c in ("R", "G", "B"):
        hit = [i for i, n in enumerate(names) if n == c or n.endswith("." + c)]
        idx.append(hit[0] if hit else names.index(c))
    return px[:, :, idx]


def write_rgb(path, img):
    img = np.ascontiguousarray(img, dtype=np.float32)
    h, w, c = img.shape
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(w, h, c, oiio.FLOAT))
    out.write_image(img)
    out.close()


def relmse(x, ref):
    """kettle compare's relMSE: mean((x - ref)^2 / (ref^2 + 0.01)) over pixels and channels."""
    return float(np.mean((x - ref) ** 2 / (ref ** 2 + 0.01)))


def relmae(x, ref):
    """relMSE's absolute counterpart: mean(|x - ref| / sqrt(ref^2 + 0.01)). Its expectation stays finite where
    a pixel's estimator has infinite variance but a finite mean (a point light inside a scattering medium)."""
    return float(np.mean(np.abs(x - ref) / np.sqrt(ref ** 2 + 0.01)))
