"""Optimisation passes: pure functions TypedMaterial -> TypedMaterial.

`optimise` runs fold, cse, narrow and dce in that order. `-O0` runs only `dce`,
because leaving out what the output does not reach is the language's rule, not
an optimisation. Before them all, always, `lower_promotes` turns the promotion
at custom-node ports into plain IR.
"""

from __future__ import annotations

from dataclasses import dataclass

from matc.ir import TypedMaterial
from matc.passes.cse import cse
from matc.passes.dce import dce
from matc.passes.fold import fold
from matc.passes.narrow import narrow
from matc.passes.promote import lower_promotes


@dataclass(frozen=True)
class PassOptions:
    optimise: bool = True  # False is -O0: no folding, shared subexpressions or narrowing
    # Narrow to what the main node reads; off for previews that show a whole value.
    narrow: bool = True


def optimise(material: TypedMaterial, options: PassOptions = PassOptions()) -> TypedMaterial:
    material = lower_promotes(material)
    if options.optimise:
        material = cse(fold(material))
        if options.narrow:
            material = narrow(material)
    return dce(material)
