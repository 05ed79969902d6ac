// The photoelastic field's classical measures (issue 16.1), beside the topology: the mean
// brightness and the mean G^2 = |grad I|^2 (the squared-gradient force proxy labs calibrate
// against load: Howell, Behringer & Veje, PRL 82, 5241 (1999); Daniels, Kollmer & Puckett, Rev. Sci. Instrum. 88, 051808 (2017))
// of a frame as read (the channel mix, before threshold, rescale, closing and downscale,
// which would change the gradient), over the region: the ROI (the whole frame, after the
// common crop, without one) and the kept pixels of the masks. Per frame and per slab.
//
// Stencil: 3x3 Sobel divided by 8 (a unit ramp gives G^2 = 1; gradient_squared(), as
// `series images --gradient`), border reflect-101, on the whole frame as read (so the
// ROI's or the crop's edge pixels see their true neighbours), then averaged over the
// region. Sobel averages across each derivative, so camera noise weighs less than with
// two-point differences, and it is the stencil of OpenCV-based lab pipelines.
//
// Slabs: N equal strips of the region along x (columns) or y (rows), the rule of the DEM's
// `measures --slabs N --slab-axis` (dem/classical_measures.hpp: a particle belongs to the
// slab of its centre, slab k = floor(u N) for u = position / length in [0, 1)): a pixel
// belongs to the slab of its centre, column c of a region W wide (c = 0 the region's left
// column) to slab floor((c + 1/2) N / W) = floor((2c + 1) N / (2W)), computed in integers;
// rows likewise from the region's top row. A slab with no kept pixel (N > W, or masked
// out) has NaN values.
#pragma once
#include <cstdint>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"

namespace forcescape::imaging {

struct ImageMeasures {
  double mean_brightness = 0, mean_g2 = 0;  // over the region's kept pixels; NaN when none
  std::int64_t pixels = 0;                  // kept pixels of the region
  // Per slab (empty without slabs): the same means over the slab's kept pixels.
  std::vector<double> slab_brightness, slab_g2;
  std::vector<std::int64_t> slab_pixels;
};

// `raw`: the frame as read (GreyImage after the channel mix). `pre`: the ROI, the masks
// (file, circle, polygon) and the common crop of the run or series; threshold, rescale,
// closing and downscale are not used. `slabs` >= 0 (0: none), `axis` 'x' or 'y'.
// The whole region's sums run in row-major order (x fastest) over the region, each slab's
// in the same order. Throws std::invalid_argument (one line, without the file: the caller
// names it): the ROI off the (cropped) frame, a mask of the wrong size, a shape that keeps
// no pixel, a frame smaller than the crop, bad slabs or axis.
ImageMeasures image_measures(const GreyImage& raw, const PreprocessOptions& pre, int slabs = 0, char axis = 'y');

}  // namespace forcescape::imaging
