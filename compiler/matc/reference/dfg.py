"""Writes dfg_table.py, `shading pbr`'s DFG table, from the code that defines it
(matc.reference.pbr.compute_dfg): `python -m matc.reference.dfg`."""

from __future__ import annotations

from pathlib import Path

from matc.reference.pbr import compute_dfg, dfg_module_text


def main() -> None:
    path = Path(__file__).with_name("dfg_table.py")
    path.write_text(dfg_module_text(compute_dfg()), encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
