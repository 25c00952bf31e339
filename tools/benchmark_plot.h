#pragma once
// The benchmark's line plots as PNG files (autopose_benchmark_pose's Figure 10), drawn into an image
// with VTK's FreeType text rendering: no OpenGL, so the benchmark needs no display.

#include <autopose/common/text_io.h>

#include <vtkFreeTypeTools.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkStdString.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** Draws text with its lower-left corner at pixel (x, y) of an RGB image (FreeType, no OpenGL:
  * the benchmark needs no display). */
inline void
drawText (vtkImageData* img, int x, int y, const std::string& text, int size = 13, double rotation = 0.0)
{
  vtkNew<vtkTextProperty> prop;
  prop->SetFontSize (size);
  prop->SetColor (0.1, 0.1, 0.1);
  prop->SetOrientation (rotation);
  vtkNew<vtkImageData> glyphs;
  int dims[2] = {0, 0};
  if (!vtkFreeTypeTools::GetInstance ()->RenderString (prop, vtkStdString (text), 72, glyphs.Get (), dims))
    return;
  int ext[6];
  glyphs->GetExtent (ext);
  int size_xy[3];
  img->GetDimensions (size_xy);
  auto* dst = static_cast<unsigned char*> (img->GetScalarPointer ());
  for (int j = ext[2]; j <= ext[3]; ++j)
    for (int i = ext[0]; i <= ext[1]; ++i) {
      const auto* src = static_cast<unsigned char*> (glyphs->GetScalarPointer (i, j, 0));
      const int u = x + i - ext[0], v = y + j - ext[2];
      if (u < 0 || v < 0 || u >= size_xy[0] || v >= size_xy[1])
        continue;
      const double alpha = src[3] / 255.0;
      unsigned char* p = dst + 3 * (v * size_xy[0] + u);
      for (int c = 0; c < 3; ++c)
        p[c] = static_cast<unsigned char> ((1.0 - alpha) * p[c] + alpha * src[c]);
    }
}

/** One line series of a plot panel. */
struct Series
{
  std::vector<double> y;
  unsigned char r, g, b;
  std::string label;
};

/** A line-plot panel (series against x) drawn into the image at horizontal offset x0. */
inline void
drawPanel (vtkImageData* img, int x0, int w, int h, const std::vector<double>& x, const std::vector<Series>& series,
           double ymax, const std::string& title, const std::string& xlabel, const std::string& ylabel)
{
  int dims[3];
  img->GetDimensions (dims);
  auto* px = static_cast<unsigned char*> (img->GetScalarPointer ());
  auto put = [&] (int i, int j, int r, int g, int bb) {
    if (i < 0 || j < 0 || i >= dims[0] || j >= dims[1])
      return;
    unsigned char* p = px + 3 * (j * dims[0] + i);  // VTK rows go up: j = 0 is the bottom
    p[0] = r;
    p[1] = g;
    p[2] = bb;
  };
  const int m = 64;
  const double xmax = x.empty () ? 1.0 : std::max (1.0, x.back ());
  auto X = [&] (double v) { return x0 + m + static_cast<int> ((w - 2 * m) * v / xmax); };
  auto Y = [&] (double v) { return m + static_cast<int> ((h - 2 * m) * v / ymax); };
  // axes and a grid line every 5 mm
  for (int i = x0 + m; i < x0 + w - m; ++i)
    put (i, m, 0, 0, 0);
  for (int j = m; j < h - m; ++j)
    put (x0 + m, j, 0, 0, 0);
  for (double g = 5; g < ymax; g += 5)
    for (int i = x0 + m; i < x0 + w - m; i += 4)
      put (i, Y (g), 180, 180, 180);
  for (double g = 5; g <= xmax; g += 5)
    for (int j = m; j < h - m; j += 4)
      put (X (g), j, 180, 180, 180);
  for (const Series& s : series)
  {
    for (std::size_t k = 0; k + 1 < x.size (); ++k)
    {
      if (std::isnan (s.y[k]) || std::isnan (s.y[k + 1]))
        continue;
      const int n = 200;
      for (int t = 0; t <= n; ++t)
      {
        const double u = static_cast<double> (t) / n;
        const int i = X (x[k] + u * (x[k + 1] - x[k])), j = Y (s.y[k] + u * (s.y[k + 1] - s.y[k]));
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj)
            put (i + di, j + dj, s.r, s.g, s.b);
      }
    }
    for (std::size_t k = 0; k < x.size (); ++k)
      if (!std::isnan (s.y[k]))
        for (int di = -4; di <= 4; ++di)
          for (int dj = -4; dj <= 4; ++dj)
            put (X (x[k]) + di, Y (s.y[k]) + dj, s.r, s.g, s.b);
  }
  for (double g = 0; g <= xmax + 1e-9; g += 5)
    drawText (img, X (g) - 6, m - 20, std::to_string (static_cast<int> (g)));
  for (double g = 0; g < ymax; g += 5)
    drawText (img, x0 + m - 26, Y (g) - 5, std::to_string (static_cast<int> (g)));
  drawText (img, x0 + w / 2 - 90, 12, xlabel, 14);
  drawText (img, x0 + 14, h / 2 - 40, ylabel, 14, 90.0);
  drawText (img, x0 + m, h - 30, title, 15);
  for (std::size_t k = 0; k < series.size (); ++k)
  {
    const int yy = h - m - 14 - 20 * static_cast<int> (k);
    for (int i = 0; i < 24; ++i)
      for (int dj = -1; dj <= 1; ++dj)
        put (x0 + m + 20 + i, yy + dj, series[k].r, series[k].g, series[k].b);
    drawText (img, x0 + m + 50, yy - 6, series[k].label);
  }
}

/** The Figure 10 PNG: left, the fit (scan -> posed mesh) against noise, as in the paper; right,
  * beside it, the vertex error against the truth. Same y scale in both panels. */
inline bool
plotPNG (const std::string& path, const std::vector<double>& x, const std::vector<double>& fit,
         const std::vector<double>& clean_fit, const std::vector<double>& v_mean, const std::vector<double>& v_rms)
{
  const int W = 1280, H = 460;
  vtkNew<vtkImageData> img;
  img->SetDimensions (W, H, 1);
  img->AllocateScalars (VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*> (img->GetScalarPointer ());
  std::fill (px, px + 3 * W * H, 255);
  double ymax = 1.0;
  for (const auto* s : {&fit, &clean_fit, &v_mean, &v_rms})
    for (double v : *s)
      if (!std::isnan (v))
        ymax = std::max (ymax, v);
  ymax *= 1.25;  // room for the legend
  drawPanel (img, 0, W / 2, H, x,
             {{fit, 200, 30, 30, "mean noisy scan -> posed mesh distance"},
              {clean_fit, 230, 140, 20, "mean clean scan -> posed mesh distance"}},
             ymax, "Fit against noise (paper Figure 10), ama_bouncing full target", "noise magnitude (mm)", "distance (mm)");
  drawPanel (img, W / 2, W / 2, H, x,
             {{v_mean, 30, 60, 200, "mean vertex error against the truth"},
              {v_rms, 20, 140, 160, "RMS vertex error against the truth"}},
             ymax, "Vertex error against the truth, same scans", "noise magnitude (mm)", "vertex error (mm)");
  try {  // whole or not at all
    autopose::writeFileAtomically (path, [&] (const std::string& temp) {
      vtkNew<vtkPNGWriter> w;
      w->SetFileName (temp.c_str ());
      w->SetInputData (img);
      w->Write ();
      return w->GetErrorCode () == 0 && std::ifstream (temp).good ();
    });
  }
  catch (const std::exception&) {
    return false;
  }
  return true;
}

} // namespace tools
} // namespace autopose
