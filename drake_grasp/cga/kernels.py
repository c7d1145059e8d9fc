"""Tables and product kernels of the algebra G(4,1), apart from the user API.

Every basis blade is a bitmap over (e1, e2, e3, e4, e5): bit 0 is e1, bit 4 is e5.
Blades are stored in the order of :data:`BLADES`: by grade, then lexicographically
("1", "e1", ..., "e5", "e12", "e13", ..., "e12345").

A bilinear product of two dense multivectors is written, for each pair of a left
blade ``i`` and a result blade ``k``, with the only right blade ``j = J[i, k]`` that
can contribute and its sign ``S[i, k]`` (zero where the product has no such term):

    c[k] = sum_i a[i] * S[i, k] * b[J[i, k]]

The geometric, outer and left-contraction products share ``J`` and differ in ``S``.
"""

from itertools import combinations

import numpy as np

#: Squares of the basis vectors e1..e5 (eq. 1 of the paper, as read in paper-notes.md).
METRIC = (1.0, 1.0, 1.0, 1.0, -1.0)
DIMENSION = 5
SIZE = 2**DIMENSION

_INDEX_TUPLES = [c for k in range(DIMENSION + 1) for c in combinations(range(DIMENSION), k)]

#: Blade names in coefficient order.
BLADES = tuple("1" if not c else "e" + "".join(str(i + 1) for i in c) for c in _INDEX_TUPLES)
#: Bitmap of each blade, in coefficient order.
BITMAPS = np.array([sum(1 << i for i in c) for c in _INDEX_TUPLES], dtype=np.int64)
#: Grade of each blade, in coefficient order.
GRADES = np.array([len(c) for c in _INDEX_TUPLES], dtype=np.int64)

_POSITION = np.empty(SIZE, dtype=np.int64)
_POSITION[BITMAPS] = np.arange(SIZE)


def blade_index(name: str) -> int:
    """Position of the blade called ``name`` (for example ``"e12"``) in :data:`BLADES`."""
    try:
        return BLADES.index(name)
    except ValueError:
        raise ValueError(f"unknown blade {name!r}; blades are {BLADES}") from None


def _basis_product_sign(bitmap_a: int, bitmap_b: int) -> float:
    """Sign of the geometric product of two basis blades, including the metric."""
    swaps = 0
    a = bitmap_a >> 1
    while a:
        swaps += bin(a & bitmap_b).count("1")
        a >>= 1
    sign = -1.0 if swaps % 2 else 1.0
    common = bitmap_a & bitmap_b
    for i in range(DIMENSION):
        if common & (1 << i):
            sign *= METRIC[i]
    return sign


def _tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    right = np.empty((SIZE, SIZE), dtype=np.int64)
    geometric = np.zeros((SIZE, SIZE))
    for i in range(SIZE):
        for k in range(SIZE):
            bitmap_j = int(BITMAPS[i] ^ BITMAPS[k])
            right[i, k] = _POSITION[bitmap_j]
            geometric[i, k] = _basis_product_sign(int(BITMAPS[i]), bitmap_j)
    bitmaps_j = BITMAPS[right]
    disjoint = (BITMAPS[:, None] & bitmaps_j) == 0
    contained = (BITMAPS[:, None] & bitmaps_j) == BITMAPS[:, None]
    return right, geometric, geometric * disjoint, geometric * contained


#: ``J[i, k]``: the right blade that meets left blade ``i`` in result blade ``k``.
J, S_GEOMETRIC, S_OUTER, S_LEFT_CONTRACTION = _tables()
#: Sign of each blade under reversion, (-1)^(k(k-1)/2).
REVERSE_SIGNS = np.where((GRADES * (GRADES - 1) // 2) % 2, -1.0, 1.0)
#: Sign of each blade under grade involution, (-1)^k.
INVOLUTION_SIGNS = np.where(GRADES % 2, -1.0, 1.0)

#: Rows per block in batched products: bounds the (rows, 32, 32) work array to 16 MiB.
_BLOCK_ROWS = 2048


def bilinear(a: np.ndarray, b: np.ndarray, signs: np.ndarray) -> np.ndarray:
    """Bilinear product of dense multivector arrays with the sign table ``signs``.

    Parameters
    ----------
    a, b : (..., 32) arrays
        Coefficients; leading axes broadcast.
    signs : (32, 32) array
        One of ``S_GEOMETRIC``, ``S_OUTER``, ``S_LEFT_CONTRACTION``.

    Returns
    -------
    (..., 32) array
    """
    if a.ndim == 1 and b.ndim == 1:
        return a @ (b[J] * signs)
    batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    a = np.broadcast_to(a, batch + (SIZE,)).reshape(-1, SIZE)
    b = np.broadcast_to(b, batch + (SIZE,)).reshape(-1, SIZE)
    out = np.empty((a.shape[0], SIZE), dtype=np.result_type(a, b))
    for start in range(0, a.shape[0], _BLOCK_ROWS):
        rows = slice(start, start + _BLOCK_ROWS)
        out[rows] = np.einsum("ni,nik->nk", a[rows], b[rows][:, J] * signs)
    return out.reshape(batch + (SIZE,))


def left_multiplication_matrix(a: np.ndarray) -> np.ndarray:
    """Matrix ``L`` with ``a * b = L @ b`` for the geometric product.

    Parameters
    ----------
    a : (..., 32) array

    Returns
    -------
    (..., 32, 32) array
        ``L[..., k, j]``.
    """
    # c[k] = sum_i a[i] S[i, k] b[J[i, k]]; for a fixed k, i -> J[i, k] is one to one,
    # so every entry (k, J[i, k]) is written once.
    matrix = np.zeros(a.shape[:-1] + (SIZE, SIZE), dtype=a.dtype)
    left, result = np.meshgrid(np.arange(SIZE), np.arange(SIZE), indexing="ij")
    matrix[..., result, J] = a[..., left] * S_GEOMETRIC
    return matrix

# Multiplication by the pseudoscalar e12345 on the right is a signed permutation:
# result blade k takes left blade DUAL_SOURCE[k] with sign DUAL_SIGNS[k].
DUAL_SOURCE = _POSITION[BITMAPS ^ (SIZE - 1)]
DUAL_SIGNS = S_GEOMETRIC[DUAL_SOURCE, np.arange(SIZE)]
#: <e_i reverse(e_i)>_0 for each blade: the weights of the squared norm.
NORM_SIGNS = S_GEOMETRIC[np.arange(SIZE), 0] * REVERSE_SIGNS

# ---- coefficient maps shared by the typed entities and versors ------------------------
#: Positions of e12, e13, e23: a Euclidean bivector.
EUCLIDEAN_BIVECTOR = np.array([blade_index(n) for n in ("e12", "e13", "e23")])
#: Positions of e14, e24, e34: with their partners e15, e25, e35 (one place on) they
#: hold the vector v of v∧e∞ = Σ v_i (e_i4 + e_i5).
INFINITY_VECTOR = np.array([blade_index(n) for n in ("e14", "e24", "e34")])
#: Position of e1234: with e1235 (one place on) it holds q of q e123∧e∞.
INFINITY_PSEUDOSCALAR = blade_index("e1234")
#: Positions of e45 = E, e1..e3, e4, e5.
E45, E4, E5 = blade_index("e45"), blade_index("e4"), blade_index("e5")


def bivector_from_vector(v: np.ndarray) -> np.ndarray:
    """Coefficients (e12, e13, e23), (..., 3), of v I_e for vectors v (..., 3)."""
    return np.stack([v[..., 2], -v[..., 1], v[..., 0]], axis=-1)


def vector_from_bivector(b: np.ndarray) -> np.ndarray:
    """The vector v with v I_e = B, (..., 3), for B given as (e12, e13, e23) coefficients."""
    return np.stack([b[..., 2], -b[..., 1], b[..., 0]], axis=-1)
