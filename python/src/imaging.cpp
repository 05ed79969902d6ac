// Photoelastic preprocessing and frame readers on numpy images.
#include <cmath>
#include <memory>
#include <stdexcept>

#include "common.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"

namespace forcescape::python {
namespace {
using imaging::GreyImage;

GreyImage grey_of(const py::array& a, const char* what) {
  if (a.ndim() != 2)
    throw py::value_error(std::string(what) + " must be a 2D grey image (height, width); got " +
                          std::to_string(a.ndim()) + "-D (pick a channel first, e.g. rgb[:, :, 1])");
  GreyImage g;
  g.height = a.shape(0);
  g.width = a.shape(1);
  const char k = a.dtype().kind();
  if ((k == 'u' || k == 'b') && a.itemsize() == 1) {
    py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> c(a);
    g.bits = 8;
    g.u8.assign(c.data(), c.data() + c.size());
  } else if (k == 'u' && a.itemsize() == 2) {
    py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast> c(a);
    g.bits = 16;
    g.u16.assign(c.data(), c.data() + c.size());
  } else {
    throw py::value_error(std::string(what) + " must be uint8 or uint16 (a camera frame); got " +
                          py::str(a.dtype()).cast<std::string>());
  }
  return g;
}

py::array numpy_of(GreyImage&& g) {
  const std::vector<py::ssize_t> shape{g.height, g.width};
  if (g.bits == 16) return to_numpy(std::move(g.u16)).attr("reshape")(shape[0], shape[1]);
  return to_numpy(std::move(g.u8)).attr("reshape")(shape[0], shape[1]);
}

py::tuple preprocess(py::array image, py::object threshold, py::object rescale, int close_radius,
                     py::object roi, py::object mask, int downscale) {
  GreyImage in = grey_of(image, "image");
  imaging::PreprocessOptions o;
  if (threshold.is_none())
    o.threshold.kind = imaging::Threshold::Kind::none;
  else if (py::isinstance<py::str>(threshold))
    o.threshold = imaging::Threshold::parse(threshold.cast<std::string>());
  else {
    o.threshold.kind = imaging::Threshold::Kind::absolute;
    o.threshold.value = threshold.cast<double>();
    if (!std::isfinite(o.threshold.value)) throw py::value_error("threshold must be finite");
  }
  if (py::isinstance<py::str>(rescale))
    o.rescale = imaging::parse_rescale(rescale.cast<std::string>());
  else if (rescale.is_none())
    o.rescale = imaging::Rescale::none;
  else {  // (lo, hi): one range for a whole sequence
    auto t = rescale.cast<std::pair<std::int64_t, std::int64_t>>();
    if (t.second <= t.first) throw py::value_error("rescale=(lo, hi) needs lo < hi");
    o.rescale = imaging::Rescale::global;
    o.global_range = imaging::Range{t.first, t.second, true};
  }
  if (close_radius < 0) throw py::value_error("close_radius must be >= 0 (0: no closing)");
  o.close_radius = close_radius;
  if (downscale < 1) throw py::value_error("downscale must be an integer >= 1");
  o.downscale = downscale;
  if (!roi.is_none()) {
    auto r = roi.cast<std::vector<std::int64_t>>();
    if (r.size() != 4) throw py::value_error("roi must be (x, y, width, height)");
    o.roi = {r[0], r[1], r[2], r[3]};
  }
  if (!mask.is_none()) o.mask = std::make_shared<GreyImage>(grey_of(mask.cast<py::array>(), "mask"));
  imaging::PreprocessInfo info;
  GreyImage out;
  {
    py::gil_scoped_release release;
    out = imaging::preprocess(in, o, &info);
  }
  return py::make_tuple(numpy_of(std::move(out)), info.threshold, info.range.lo, info.range.hi);
}

py::array gradient(py::array image) {
  GreyImage in = grey_of(image, "image");
  imaging::FloatImage f;
  {
    py::gil_scoped_release release;
    f = imaging::gradient_squared(in);
  }
  const auto h = f.height, w = f.width;
  return to_numpy(std::move(f.data)).attr("reshape")(h, w);
}

py::array read_image(const std::string& path, const std::string& channel) {
  auto mix = imaging::ChannelMix::parse(channel);
  GreyImage g;
  {
    py::gil_scoped_release release;
    g = imaging::read_grey_image(path, mix);
  }
  return numpy_of(std::move(g));
}

struct Frames {
  std::unique_ptr<imaging::FrameSource> src;
};

}  // namespace

void bind_imaging(py::module_& m) {
  m.def("preprocess", &preprocess);
  m.def("gradient_squared", &gradient);
  m.def("read_image", &read_image);
  py::class_<Frames>(m, "FrameSource")
      .def(py::init([](const std::string& spec, const std::string& channel) {
        return Frames{imaging::open_frames(spec, imaging::ChannelMix::parse(channel))};
      }))
      .def("size", [](const Frames& f) { return f.src->size(); })
      .def("name", [](const Frames& f, std::int64_t i) { return f.src->name(i); })
      .def("path", [](const Frames& f, std::int64_t i) { return f.src->path(i); })
      .def("description", [](const Frames& f) { return f.src->description(); })
      .def("rewind", [](Frames& f) { f.src->rewind(); })
      .def("read", [](Frames& f, std::int64_t i) -> py::object {
        std::optional<GreyImage> g;
        {
          py::gil_scoped_release release;
          g = f.src->read(i);
        }
        if (!g) return py::none();
        return numpy_of(std::move(*g));
      });
}

}  // namespace forcescape::python
