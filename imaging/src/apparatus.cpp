// Apparatus frames: masked pixels outside the cubical complex (a value below the floor,
// which never enters: docs/architecture.md, "The floor"), frame sizes from headers, and
// the size-mismatch refusal (issue 16.4). See apparatus.hpp for the exactness argument.
#include "forcescape/imaging/apparatus.hpp"

#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include "forcescape/common/cancel.hpp"
#include "forcescape/common/parallel.hpp"

namespace forcescape::imaging {

namespace {

// A float strictly below `floor` (any pixel with it never enters).
float below_floor(double floor) {
  float m = static_cast<float>(std::min(floor, 0.0) - 1.0);
  while (std::isfinite(m) && !(static_cast<double>(m) < floor))
    m = std::nextafter(m, -std::numeric_limits<float>::infinity());
  if (!std::isfinite(m))
    throw std::invalid_argument("a mask needs a floor within the float range (masked pixels go below it)");
  return m;
}

void check_size(std::int64_t w, std::int64_t h, const std::vector<std::uint8_t>& kept) {
  if (!kept.empty() && kept.size() != static_cast<std::size_t>(w * h))
    throw std::invalid_argument("the mask of the complex has " + std::to_string(kept.size()) + " pixels, the image " +
                                std::to_string(w * h));
}

}  // namespace

MaskedFiltration::MaskedFiltration(const GreyImage& img, const std::vector<std::uint8_t>& kept,
                                   const topology::CubicalOptions& opt)
    : opt_(opt), inner_(opt), img_(&img) {
  check_size(img.width, img.height, kept);
  const auto n = static_cast<std::size_t>(img.size());
  if (!kept.empty()) {
    img_ = nullptr;
    if (img.bits == 8 && opt.floor <= 0) {
      // Lifted: v + 1 for kept pixels, 0 for masked ones. Floor' = 1 (floor 0) or 1/2
      // (floor < 0) lets exactly the kept pixels in, and v + 1 > floor' <=> v > floor,
      // v + 1 >= floor' <=> v >= floor for every level v: the same pairs, one level up.
      lifted_ = true;
      inner_.floor = opt.floor == 0 ? 1.0 : 0.5;
      u16_.resize(n);
      for (std::size_t i = 0; i < n; ++i) u16_[i] = kept[i] ? static_cast<std::uint16_t>(img.u8[i] + 1) : 0;
    } else if (opt.floor > 0 && img.bits == 8) {
      u16_.resize(n);  // 0 < floor never enters: no lift needed
      for (std::size_t i = 0; i < n; ++i) u16_[i] = kept[i] ? img.u8[i] : 0;
    } else if (opt.floor > 0) {
      u16_.resize(n);
      for (std::size_t i = 0; i < n; ++i) u16_[i] = kept[i] ? img.u16[i] : 0;
    } else {  // 16-bit, floor <= 0: float levels are exact up to 2^24
      const float out = below_floor(opt.floor);
      f32_.resize(n);
      for (std::size_t i = 0; i < n; ++i) f32_[i] = kept[i] ? static_cast<float>(img.u16[i]) : out;
    }
  }
  shape_ = {img.width, img.height};
  compute();
}

MaskedFiltration::MaskedFiltration(const FloatImage& field, const std::vector<std::uint8_t>& kept,
                                   const topology::CubicalOptions& opt)
    : opt_(opt), inner_(opt), field_(&field) {
  check_size(field.width, field.height, kept);
  if (!kept.empty()) {
    field_ = nullptr;
    const float out = below_floor(opt.floor);
    f32_.resize(field.data.size());
    for (std::size_t i = 0; i < f32_.size(); ++i) f32_[i] = kept[i] ? field.data[i] : out;
  }
  shape_ = {field.width, field.height};
  compute();
}

void MaskedFiltration::compute() {
  const std::int64_t w = shape_.first, h = shape_.second;
  if (img_ && img_->bits == 8)
    diagram_ = topology::cubical_persistence(topology::GridView<std::uint8_t>{img_->u8.data(), w, h, 1}, inner_);
  else if (img_)
    diagram_ = topology::cubical_persistence(topology::GridView<std::uint16_t>{img_->u16.data(), w, h, 1}, inner_);
  else if (field_)
    diagram_ = topology::cubical_persistence(topology::GridView<float>{field_->data.data(), w, h, 1}, inner_);
  else if (!u16_.empty())
    diagram_ = topology::cubical_persistence(topology::GridView<std::uint16_t>{u16_.data(), w, h, 1}, inner_);
  else
    diagram_ = topology::cubical_persistence(topology::GridView<float>{f32_.data(), w, h, 1}, inner_);
  if (lifted_) {
    for (auto& p : diagram_.points) {
      p.birth -= 1;
      p.death = p.essential ? opt_.floor : p.death - 1;
    }
    diagram_.floor = opt_.floor;
  }
}

std::vector<topology::ImageRepresentative> MaskedFiltration::representatives(const std::vector<std::size_t>& points) const {
  const std::int64_t w = shape_.first, h = shape_.second;
  if (img_ && img_->bits == 8)
    return topology::image_representatives(topology::GridView<std::uint8_t>{img_->u8.data(), w, h, 1}, diagram_, inner_, points);
  if (img_)
    return topology::image_representatives(topology::GridView<std::uint16_t>{img_->u16.data(), w, h, 1}, diagram_, inner_, points);
  if (field_)
    return topology::image_representatives(topology::GridView<float>{field_->data.data(), w, h, 1}, diagram_, inner_, points);
  if (lifted_) {  // the diagram of the lifted grid again (one level up, essential deaths at floor')
    topology::Diagram up = diagram_;
    for (auto& p : up.points) {
      p.birth += 1;
      p.death = p.essential ? inner_.floor : p.death + 1;
    }
    up.floor = inner_.floor;
    return topology::image_representatives(topology::GridView<std::uint16_t>{u16_.data(), w, h, 1}, up, inner_, points);
  }
  if (!u16_.empty())
    return topology::image_representatives(topology::GridView<std::uint16_t>{u16_.data(), w, h, 1}, diagram_, inner_, points);
  return topology::image_representatives(topology::GridView<float>{f32_.data(), w, h, 1}, diagram_, inner_, points);
}

std::pair<std::int64_t, std::int64_t> png_header_size(const std::string& path) {
  {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[24];
    if (in && in.read(reinterpret_cast<char*>(h), sizeof h) &&
        std::memcmp(h, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(h + 12, "IHDR", 4) == 0) {
      const auto be = [&](int at) {
        return (std::int64_t(h[at]) << 24) | (std::int64_t(h[at + 1]) << 16) | (std::int64_t(h[at + 2]) << 8) |
               std::int64_t(h[at + 3]);
      };
      if (be(16) > 0 && be(20) > 0) return {be(16), be(20)};
    }
  }
  return {-1, -1};
}

std::pair<std::int64_t, std::int64_t> frame_size(const std::string& path) {
  if (auto wh = png_header_size(path); wh.first > 0) return wh;
  const GreyImage g = read_grey_image(path);
  return {g.width, g.height};
}

CommonCrop common_crop(FrameSource& src, std::int64_t max_frames, int threads, bool strict) {
  std::mutex m;
  std::int64_t next = 0;
  CommonCrop c;
  std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> sizes;
  std::map<std::int64_t, std::exception_ptr> unreadable;  // strict: the lowest is thrown
  const std::int64_t end = max_frames >= 0 && src.size() >= 0 ? std::min(src.size(), max_frames)
                                                              : (src.size() >= 0 ? src.size() : max_frames);
  bool done = false;
  const auto bad = [&](std::int64_t i) {  // under m
    if (strict) unreadable.emplace(i, std::current_exception());
  };
  auto body = [&] {
    for (;;) {
      common::poll_cancel();  // once a frame
      std::int64_t i = 0;
      std::pair<std::int64_t, std::int64_t> wh{-1, -1};
      {
        std::lock_guard<std::mutex> lk(m);
        if (done || (end >= 0 && next >= end)) return;
        i = next++;
        if (!src.random_access()) {  // decoded in order, under the lock
          try {
            auto img = src.read(i);
            if (!img) done = true;
            else wh = {img->width, img->height};
          } catch (const common::Cancelled&) {
            throw;
          } catch (const std::exception&) {
            bad(i);
          }
        }
      }
      if (src.random_access()) {
        try {
          wh = png_header_size(src.path(i));  // a PNG file is one frame
          if (wh.first < 0) {
            auto img = src.read(i);
            if (!img) continue;
            wh = {img->width, img->height};
          }
        } catch (const common::Cancelled&) {
          throw;
        } catch (const std::exception&) {
          std::lock_guard<std::mutex> lk(m);
          bad(i);
          continue;
        }
      }
      if (wh.first < 0) continue;
      std::lock_guard<std::mutex> lk(m);
      ++sizes[wh];
      c.width = c.frames ? std::min(c.width, wh.first) : wh.first;
      c.height = c.frames ? std::min(c.height, wh.second) : wh.second;
      ++c.frames;
    }
  };
  const int n = src.random_access() ? static_cast<int>(common::thread_count(threads)) : 1;
  common::parallel_for(static_cast<std::size_t>(n), n, [&](std::size_t) { body(); });
  src.rewind();
  if (!unreadable.empty()) std::rethrow_exception(unreadable.begin()->second);
  if (c.frames > 0) c.cut = c.frames - sizes[{c.width, c.height}];
  return c;
}

std::string size_mismatch(std::int64_t w, std::int64_t h, std::int64_t first, std::int64_t first_w,
                          std::int64_t first_h) {
  const auto sz = [](std::int64_t a, std::int64_t b) { return std::to_string(a) + "x" + std::to_string(b); };
  return sz(w, h) + ", the first frame (frame " + std::to_string(first) + ") is " + sz(first_w, first_h) +
         ": differ by " + sz(std::abs(first_w - w), std::abs(first_h - h)) +
         " pixels; --common-crop crops every frame to the smallest width and height (" +
         sz(std::min(w, first_w), std::min(h, first_h)) + " for these two)";
}

}  // namespace forcescape::imaging
