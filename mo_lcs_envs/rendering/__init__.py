"""Drawing for the environments: one grid renderer (numpy frames, text, pygame window) and file output.

Nothing here imports pygame or Pillow at import time; they are loaded when a frame or file is made.
"""

from mo_lcs_envs.rendering.grid import GridRenderer
from mo_lcs_envs.rendering.video import save_gif, save_png

__all__ = ["GridRenderer", "save_gif", "save_png"]
