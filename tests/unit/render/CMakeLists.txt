# SPDX-License-Identifier: MIT
fabmark_test(render_test
  SOURCES surface_renderer_test.cpp marker_texture_test.cpp
  LIBS fabmark_render fabmark_sim fabmark_compensation)
