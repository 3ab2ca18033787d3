"""The sweep's grid and its partitions (deterministic: a point's id is its index)."""
import hashlib
import itertools
import json

import numpy as np

FULL = dict(
    lts_ratio=[float(x) for x in np.geomspace(0.1, 11.0, 20)],
    eps0=[0.033, 0.049, 0.1],
    duration=[float(x) for x in np.geomspace(0.1, 2.0, 10)],
    activation=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.85, 1.0],
    direction=["shortening", "lengthening"],
)
QUICK = dict(
    lts_ratio=[float(x) for x in np.geomspace(0.1, 11.0, 6)],
    eps0=[0.033, 0.1],
    duration=[0.1, 0.3, 0.8, 2.0],
    activation=[0.2, 0.6, 1.0],
    direction=["shortening", "lengthening"],
)


def points(spec):
    keys = list(spec)
    out = []
    for i, values in enumerate(itertools.product(*(spec[k] for k in keys))):
        p = dict(zip(keys, values))
        p["point_id"] = i
        out.append(p)
    return out


def spec_hash(spec, extra=""):
    return hashlib.sha256((json.dumps(spec, sort_keys=True) + extra).encode()).hexdigest()[:12]


def partitions(pts, size):
    return [pts[i:i + size] for i in range(0, len(pts), size)]
