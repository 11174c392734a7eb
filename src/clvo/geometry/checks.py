"""Shape and dtype checks at the public entry points (geometry, models, losses): a wrong tensor
is a ValueError that gives the expected shape, not an error from deep inside a matmul."""

import torch


def describe(trailing: tuple, leading: int | None) -> str:
    dims = ["*" if d is None else "|".join(map(str, d)) if isinstance(d, tuple) else str(d) for d in trailing]
    return "(" + ", ".join((["..."] if leading is None else ["B"] * leading) + dims) + ")"


def check_tensor(x, name: str, trailing: tuple, leading: int | None = None, floating: bool = True) -> None:
    """``x`` must be a tensor whose last dimensions are ``trailing`` (an int fixed, None any, a tuple
    of ints one of them) after exactly ``leading`` batch dimensions (None: any number)."""
    want = describe(trailing, leading)
    if not isinstance(x, torch.Tensor):
        raise ValueError(f"{name} must be a tensor of shape {want}, got {type(x).__name__}")
    if floating and not x.is_floating_point():
        raise ValueError(f"{name} must be a floating-point tensor of shape {want}, got dtype {x.dtype}")
    n = len(trailing)
    ok = x.dim() >= n and (leading is None or x.dim() == leading + n)
    for d, s in zip(trailing, x.shape[x.dim() - n:] if ok else ()):
        if (isinstance(d, int) and s != d) or (isinstance(d, tuple) and s not in d):
            ok = False
    if not ok:
        raise ValueError(f"{name} must have shape {want}, got {tuple(x.shape)}")
