"""Drawing for the environments: one grid renderer (numpy frames, text, pygame window) and file output.

Nothing here imports pygame or Pillow at import time; they are loaded when a frame or file is made.
"""

from mo_lcs_envs.rendering.grid import GridRenderer
from mo_lcs_envs.rendering.video import mp4_available, save_gif, save_mp4, save_png

__all__ = ["GridRenderer", "mp4_available", "save_gif", "save_mp4", "save_png"]
