"""How far the GPU may stray from the CPU reference, declared by each technique beside its
options, with the measured reason: a Tolerance around one reference picture (the spec and
llvmpipe models) and a Cap on the conformance intervals' unconstrained share, each chosen
per state by Rules. app.compare looks them up (tolerance_for, cap_for) and judges by them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerance:
    """Per-channel error allowed on every pixel that is not a tie (in 8-bit steps, LSB), the
    share of tie pixels allowed (ties hide nothing when they are this rare), and why. Where
    hardware may rightly do otherwise (trilinear weights, anisotropic footprints) the bound
    is statistical too: the share of non-tie pixels within 1 and within 2 LSB, and PSNR."""

    max_lsb: int
    max_tie_share: float
    reason: str
    min_within_1: float = 0.0
    min_within_2: float = 0.0
    min_psnr_db: float = 0.0
    statistical: bool = False  # measure every pixel, ties too: the algorithms differ anyway


@dataclass(frozen=True)
class Cap:
    """The conformance verdict's bound: every pixel inside its interval, and at most this
    share of the pixels unconstrained (an interval wider than conformance.UNCONSTRAINED_LSB
    says little), and why that many: the share measured at the specification's minimum
    precision, at 128 x 128 over every state on llvmpipe and softpipe, with headroom."""

    max_unconstrained: float
    reason: str


@dataclass(frozen=True)
class Numbers:
    """A condition on a Range option: its value is a number (not one of the range's names),
    greater than `above`, less than `below` and at most `at_most`; `fractional`: not a whole
    number."""

    above: float = -math.inf
    below: float = math.inf
    at_most: float = math.inf
    fractional: bool = False

    def __contains__(self, value) -> bool:
        if isinstance(value, str) or not isinstance(value, (int, float)):
            return False
        return (self.above < value < self.below and value <= self.at_most
                and (not self.fractional or value != int(value)))


@dataclass(frozen=True)
class Rule:
    """`bound` where every condition holds. A condition names an option (or, in tolerances,
    "model": the reference's arithmetic, "spec" or "llvmpipe") and gives its value, a tuple
    of values (any of them), or Numbers."""

    when: Mapping[str, object]
    bound: Tolerance | Cap


@dataclass(frozen=True, init=False)
class Rules:
    """A technique's bounds of one kind: the first rule that holds wins, else `default`."""

    rules: tuple[Rule, ...]
    default: Tolerance | Cap

    def __init__(self, *rules: Rule, default: Tolerance | Cap):
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "default", default)


# Where any technique's intervals say little: the caps of a technique that declares none.
TEXEL_EDGES = Cap(0.30, "texel edges, level boundaries and owned edges, where either answer is "
                        "allowed")
DEFAULT_CAPS = Rules(default=TEXEL_EDGES)
