"""A sphinx-gallery image scraper for the GIF animations an example writes.

An example that writes ``*.gif`` into its working directory (sphinx-gallery runs each example
from its own folder, ``docs/examples``) gets each new GIF moved into the gallery's image folder
and embedded under the code block that wrote it, after the matplotlib figures of that block.
This is the scraper pattern of sphinx-gallery's "Write a custom image scraper" guide, for GIFs.
Run by hand, the example simply leaves the GIF where it was written.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from sphinx_gallery.scrapers import figure_rst


def gif_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Move the GIFs the block wrote next to the example into the gallery and return their reST."""
    folder = Path(block_vars["src_file"]).parent
    images = []
    for gif in sorted(folder.glob("*.gif")):
        target = Path(next(block_vars["image_path_iterator"])).with_suffix(".gif")
        shutil.move(str(gif), target)
        images.append(str(target))
    return figure_rst(images, gallery_conf["src_dir"]) if images else ""
