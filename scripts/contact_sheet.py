"""docs/examples.png: every example material (rows) on every mesh (columns),
pasted from the golden images the preview tests keep (tests/golden/images)."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
MESHES = ("sphere", "cube", "cylinder", "teapot", "plane")


def main() -> None:
    images = ROOT / "tests" / "golden" / "images"
    names = sorted({path.name.split("-")[0] for path in images.glob("*.png")})
    sheet = Image.new("RGB", (128 * len(MESHES), 128 * len(names)))
    for row, name in enumerate(names):
        for column, mesh in enumerate(MESHES):
            sheet.paste(Image.open(images / f"{name}-{mesh}.png"), (column * 128, row * 128))
    sheet.save(ROOT / "docs" / "examples.png")


if __name__ == "__main__":
    main()
