// libforcescape_h5md.so: the HDF5 side of the H5MD reader (see dem/src/h5md_plugin.hpp for
// why it is a plugin). Reads H5MD 1.1 files (P. H. Colberg et al., Comput. Phys. Commun.
// 185, 2014; nongnu.org/h5md, spec 1.1.0) with the serial HDF5 C API:
//
//   /h5md                         +-- version: Integer[2] (major 1)
//   /particles/<group>/box        +-- dimension (2|3), +-- boundary String[D] (periodic|none)
//                                 \-- edges: Float[D] (or [D][D] diagonal, or time-dependent)
//                                 \-- (offset): Float[D] (lower corner; default 0)
//   /particles/<group>/position   time-dependent {step, (time), value[T][N][D]} or [N][D]
//   /particles/<group>/(id, species, velocity, mass, radius | diameter)
//   /connectivity/<contacts>      pairs Integer[T][M][2] (or [M][2]): row indices of the
//                                 particles group (H5MD 1.1 tuple lists); -1 = unused row
//   /observables/<contacts>/<q>   per-contact quantities [T][M] or [T][M][D], row m is pair m
//
// A time-dependent element's `step` is a [T] dataset or a scalar increment with an optional
// `offset` attribute (H5MD 1.1, proposal 100). Frames are position's samples; every other
// time-dependent element is matched by step. Particle rows whose id is -1 (H5MD's fill value
// for a varying number of particles) are not particles. docs/dem.md has the convention.
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "forcescape/common/hdf5_number_type.hpp"
#include "forcescape/common/number_format.hpp"
#include "h5md_plugin.hpp"

namespace {

using forcescape::dem::DumpFrame;
using forcescape::dem::DumpKind;
using forcescape::dem::detail::H5mdLayout;
using forcescape::dem::detail::H5mdRequest;
using forcescape::dem::detail::H5mdV1;
using forcescape::dem::Box;

struct Silence {  // no HDF5 error stack on stderr: every failure becomes one line of ours
  Silence() {
    H5dont_atexit();  // as the store does (pipeline/src/store.cpp): no shutdown handler
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};

class Hid {
 public:
  Hid() = default;
  Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Hid(Hid&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_, close_ = o.close_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

// A number from the file in a message: an integer when it is one in range, else %g (a
// cast of 1e20 to an integer type is undefined: finding H4, docs/fuzzing.md).
std::string num_text(double v) {
  if (std::fabs(v) < 9e18 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  return forcescape::common::format_significant(v, 6);
}

std::string shape_text(const std::vector<hsize_t>& d) {
  if (d.empty()) return "a scalar";
  std::string s = "shape ";
  for (hsize_t v : d) {
    s += '[';
    s += std::to_string(v);
    s += ']';
  }
  return s;
}

// ---- object headers checked against the file before libhdf5 loads them ---------------
//
// Finding H1 (docs/fuzzing.md): libhdf5 1.10.8 allocates an object header's continuation
// chunk at the length its continuation message declares, before it reads it and without
// comparing it with the end of the file (only speculative loads are checked), so one
// damaged length (0xc8 -> 0x40000000c8) asked malloc for 256 GB on a 21 KB file. Before an
// object's header is loaded (H5Oexists_by_name, H5Oopen, H5Gopen2, H5Dopen2 all load it),
// its address is taken from the link (H5Lget_info: the parent's header or link storage,
// already loaded) and its header read here, raw: version 1 (16-byte prefix, 8-byte message
// headers) or version 2 ("OHDR"/"OCHK", 1-byte types): chunk 0 and every continuation
// chunk must lie inside the file. A header that does not parse otherwise is left to
// libhdf5 (its own checks, its own error), and so are soft and external links.
struct RawFile {
  std::string path;
  std::uint64_t eof = 0;   // bytes after the base address (HDF5 addresses are relative to it)
  std::uint64_t base = 0;  // the user block's size
  std::size_t sizeof_addr = 8, sizeof_size = 8;
  std::ifstream in;  // the file, read raw
  // Headers walked and passed (with a group's heap and B-tree): each object's once per
  // open, however many paths below it are asked for (exists() walks every prefix).
  std::unordered_set<std::uint64_t> checked;
};
RawFile g_raw;  // the file being opened (opens and reads are serial); reset when open ends

bool raw_read(std::uint64_t addr, unsigned char* buf, std::size_t n) {
  if (addr > g_raw.eof || n > g_raw.eof - addr) return false;
  std::ifstream& in = g_raw.in;
  in.clear();
  in.seekg(static_cast<std::streamoff>(g_raw.base + addr));
  in.read(reinterpret_cast<char*>(buf), static_cast<std::streamsize>(n));
  return in.gcount() == static_cast<std::streamsize>(n);
}

std::uint64_t le_value(const unsigned char* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t k = n; k-- > 0;) v = (v << 8) | p[k];
  return v;
}

[[noreturn]] void past_the_end(const std::string& path, const char* what, std::uint64_t addr, std::uint64_t len) {
  fail(path + ": damaged object header (" + what + " at byte " + std::to_string(addr) + " declares " +
       std::to_string(len) + " bytes, past the end of the file's " + std::to_string(g_raw.eof) + ")");
}

// An attribute message (type 0x0C) as libhdf5 1.10.8 decodes it (H5O_attr_decode):
// version 1-3, flags (versions 2, 3: bit 0 a shared type, bit 1 a shared space), the
// sizes of the name, the type and the space, (version 3) the name's encoding; then the
// name, the type and the space, each padded to 8 bytes in version 1; then the values.
// libhdf5 finds the type and the space where the declared sizes put them but decodes each
// to its own end, whatever its declared size, and then copies elements x value size bytes
// from the values' offset (finding H8): the count and the value size are read that way
// here. The one parser of the header walk's checks (H5, H8) and the string check (H2).
struct AttributeMessage {
  std::vector<unsigned char> bytes;  // the whole message
  unsigned version = 0;              // 1-3; 0: another version (left to libhdf5)
  std::uint64_t name_size = 0, type_size = 0, space_size = 0;  // as declared
  std::uint64_t type_at = 0, space_at = 0, values_at = 0;       // offsets in `bytes`
  bool fits = false;                 // the (padded) name, type and space lie inside the message
  std::string name;                  // (fits) without its terminating NUL
  // (fits; the type and the space stored here, not shared, and inside the message; the
  // space of version 1 or 2 with rank <= 32, as libhdf5 requires)
  bool counted = false;
  unsigned type_class = 0;       // the type's class (9: variable-length)
  std::uint64_t value_size = 0;  // bytes a value takes here (variable-length: a global heap ID)
  // (class 9) the base type's element size, as libhdf5 decodes it (~0: not in the message)
  std::uint64_t vlen_base_size = ~std::uint64_t{0};
  std::uint64_t count = 0;       // values the space declares (a null space: 0; absurd: 2^41)
  std::uint64_t room() const { return bytes.size() - values_at; }  // (fits) bytes for values
};

AttributeMessage parse_attribute(std::vector<unsigned char> message) {
  AttributeMessage a;
  a.bytes = std::move(message);
  const std::vector<unsigned char>& m = a.bytes;
  if (m.size() < 8 || m[0] < 1 || m[0] > 3) return a;
  a.version = m[0];
  a.name_size = le_value(&m[2], 2), a.type_size = le_value(&m[4], 2), a.space_size = le_value(&m[6], 2);
  const auto pad = [&](std::uint64_t x) { return a.version == 1 ? (x + 7) / 8 * 8 : x; };
  const std::uint64_t name_at = a.version == 3 ? 9 : 8;
  a.type_at = name_at + pad(a.name_size);
  a.space_at = a.type_at + pad(a.type_size);
  a.values_at = a.space_at + pad(a.space_size);
  if (!(a.fits = a.values_at <= m.size())) return a;
  a.name.assign(reinterpret_cast<const char*>(&m[name_at]), a.name_size > 0 ? a.name_size - 1 : 0);
  const bool shared = a.version >= 2 && (m[1] & 3) != 0;
  if (shared || a.type_at + 8 > m.size() || a.space_at + 4 > m.size()) return a;
  const unsigned cls = m[a.type_at] & 0x0F, sv = m[a.space_at], rank = m[a.space_at + 1];
  const std::size_t ss = g_raw.sizeof_size, dims_at = a.space_at + (sv == 1 ? 8 : 4);
  if ((sv != 1 && sv != 2) || rank > 32 || dims_at + rank * ss > m.size()) return a;
  a.type_class = cls;
  a.value_size = cls == 9 ? 4 + g_raw.sizeof_addr + 4 : le_value(&m[a.type_at + 4], 4);
  if (cls == 9 && a.type_at + 16 <= m.size()) a.vlen_base_size = le_value(&m[a.type_at + 12], 4);
  a.count = (sv == 2 && m[a.space_at + 3] == 2) ? 0 : 1;  // a null space holds nothing
  for (unsigned k = 0; a.count != 0 && k < rank; ++k) {
    const std::uint64_t dim = le_value(&m[dims_at + k * ss], ss);
    if (dim != 0 && a.count > (std::uint64_t{1} << 40) / dim) a.count = std::uint64_t{1} << 41;  // absurd
    else a.count *= dim;
  }
  a.counted = true;
  return a;
}

using AttributeVisitor = std::function<void(const AttributeMessage&)>;

// Findings H5 and H8: an attribute message whose name, type and space run past it, or
// whose values (as many as its space declares, of its type's size) it cannot hold, made
// libhdf5 read past the message's buffer. Shared types or spaces are messages elsewhere:
// left to libhdf5. A message that passes goes to `visit`.
void check_attribute(const std::string& path, std::uint64_t pos, std::uint64_t data, std::uint64_t size,
                     const AttributeVisitor* visit) {
  std::vector<unsigned char> m(static_cast<std::size_t>(size));
  if (size < 8 || !raw_read(data, m.data(), m.size())) past_the_end(path, "an attribute message", pos, size);
  const AttributeMessage a = parse_attribute(std::move(m));
  if (a.version == 0) return;
  if (!a.fits)
    fail(path + ": damaged object header (an attribute message of " + std::to_string(size) +
         " bytes declares a name, type and space of " + std::to_string(a.name_size + a.type_size + a.space_size) + ")");
  if (a.counted && a.value_size != 0 && a.count > a.room() / a.value_size)
    fail(path + ": damaged object header (an attribute message of " + std::to_string(size) + " bytes declares " +
         std::to_string(a.count) + " values of " + std::to_string(a.value_size) + " bytes, which it cannot hold)");
  if (visit) (*visit)(a);
}

// Finding H10 (docs/fuzzing.md): a v1 group's B-tree node whose child is the undefined
// address: libhdf5 1.10.8 loaded the symbol node from it (H5G__node_sumup under
// H5Gget_info) and copied to address 0. Every node of the group's B-tree ("TREE", type 0:
// keys are heap offsets of the lengths' width) and every symbol node ("SNOD") it points to
// must be one, inside the file.
void check_group_btree(const std::string& path, std::uint64_t root) {
  const std::size_t sa = g_raw.sizeof_addr, ss = g_raw.sizeof_size;
  const auto damaged = [&](const char* what, std::uint64_t at) {
    fail(path + ": damaged object header (its group's " + what + " at byte " + std::to_string(at) + " is damaged)");
  };
  std::vector<std::pair<std::uint64_t, int>> todo{{root, -1}};
  std::size_t nodes = 0;
  unsigned char h[16];
  while (!todo.empty()) {
    const auto [at, want_level] = todo.back();
    todo.pop_back();
    if (++nodes > 4096) return;  // a large group: libhdf5 checks the rest itself
    if (!raw_read(at, h, 8) || std::memcmp(h, "TREE", 4) != 0 || h[4] != 0 ||
        (want_level >= 0 && h[5] != want_level))
      damaged("B-tree node", at);
    const unsigned level = h[5], entries = static_cast<unsigned>(le_value(h + 6, 2));
    const std::uint64_t bytes = 8 + 2 * sa + entries * (ss + sa) + ss;
    if (at > g_raw.eof || bytes > g_raw.eof - at) damaged("B-tree node", at);
    for (unsigned k = 0; k < entries; ++k) {
      unsigned char c[8];
      if (!raw_read(at + 8 + 2 * sa + ss + k * (ss + sa), c, sa)) damaged("B-tree node", at);
      const std::uint64_t child = le_value(c, sa);
      if (level > 0) {
        todo.emplace_back(child, static_cast<int>(level) - 1);
        continue;
      }
      if (!raw_read(child, h, 8) || std::memcmp(h, "SNOD", 4) != 0) damaged("symbol node", child);
      const std::uint64_t syms = le_value(h + 6, 2), node = 8 + syms * (2 * sa + 24);
      if (child > g_raw.eof || node > g_raw.eof - child) damaged("symbol node", child);
    }
  }
}

// A v1 group's symbol table message (its B-tree's and local heap's addresses): finding H6
// (a local heap declaring 1 TB, allocated by libhdf5 before it read it), H9 (a B-tree or
// heap address outside the file, here the undefined address, all ones: libhdf5 1.10.8
// loaded the heap from it and copied to address 0, SIGSEGV in the release binary too) and
// H10 (the B-tree's nodes).
void check_symbol_table(const std::string& path, std::uint64_t data) {
  const std::size_t sa = g_raw.sizeof_addr, ss = g_raw.sizeof_size;
  unsigned char t[16], hp[40];
  if (!raw_read(data, t, 2 * sa)) return;
  const std::uint64_t tree = le_value(t, sa), heap = le_value(t + sa, sa);
  const std::uint64_t heap_head = 8 + 2 * ss + sa;
  if (tree > g_raw.eof || tree + 8 > g_raw.eof || heap > g_raw.eof || heap_head > g_raw.eof - heap)
    fail(path + ": damaged object header (its group's symbol table points to byte " +
         std::to_string(tree > g_raw.eof || tree + 8 > g_raw.eof ? tree : heap) + ", past the end of the file's " +
         std::to_string(g_raw.eof) + ")");
  if (raw_read(heap, hp, 8 + 2 * ss + sa) && std::memcmp(hp, "HEAP", 4) == 0) {
    const std::uint64_t dsize = le_value(hp + 8, ss), daddr = le_value(hp + 8 + 2 * ss, sa);
    if (daddr > g_raw.eof || dsize > g_raw.eof - daddr) past_the_end(path, "its group's local heap", daddr, dsize);
  }
  check_group_btree(path, tree);
}

struct Chunk {
  std::uint64_t begin, end;  // its messages
};

// A continuation message: the chunk it names, which must lie inside the file, joins
// `todo`. False when the message is too short to name one (the rest of its chunk is then
// left to libhdf5).
bool follow_continuation(const std::string& path, std::uint64_t data, std::uint64_t size, bool v2,
                         std::vector<Chunk>& todo) {
  unsigned char d[16];
  const std::size_t n = g_raw.sizeof_addr + g_raw.sizeof_size;
  if (n > sizeof d || size < n || !raw_read(data, d, n)) return false;
  const std::uint64_t at = le_value(d, g_raw.sizeof_addr), len = le_value(d + g_raw.sizeof_addr, g_raw.sizeof_size);
  if (at > g_raw.eof || len > g_raw.eof - at) past_the_end(path, "a continuation chunk", at, len);
  if (v2) {
    if (len >= 8) todo.push_back({at + 4, at + len - 4});  // "OCHK" ... checksum
  } else {
    todo.push_back({at, at + len});
  }
  return true;
}

// Chunk 0 of the header at `addr` (version 1: a 16-byte prefix; version 2: "OHDR"), which
// must lie inside the file. False when the header is neither (libhdf5 says what is wrong).
bool first_chunk(const std::string& path, std::uint64_t addr, bool& v2, Chunk& chunk) {
  unsigned char h[32];
  if (!g_raw.in.is_open() || !raw_read(addr, h, 16)) return false;
  v2 = std::memcmp(h, "OHDR", 4) == 0;
  if (!v2 && h[0] != 1) return false;
  if (v2) {
    if (h[4] != 2) return false;
    const unsigned flags = h[5];
    std::size_t off = 6 + ((flags & 0x20) ? 16 : 0) + ((flags & 0x10) ? 4 : 0);
    const std::size_t width = std::size_t{1} << (flags & 3);
    if (!raw_read(addr + off, h, width)) return false;
    const std::uint64_t size = le_value(h, width);
    if (addr + off + width > g_raw.eof || size + 4 > g_raw.eof - (addr + off + width))
      past_the_end(path, "its first chunk", addr, size);
    chunk = {addr + off + width, addr + off + width + size};
  } else {
    const std::uint64_t size = le_value(h + 8, 4);
    if (size > g_raw.eof - std::min(g_raw.eof, addr + 16)) past_the_end(path, "its first chunk", addr, size);
    chunk = {addr + 16, addr + 16 + size};
  }
  return true;
}

// The messages of one chunk: attributes, a group's symbol table and continuations are
// checked; a message that runs past the chunk ends it (left to libhdf5).
void walk_chunk(const std::string& path, const Chunk& c, bool v2, std::vector<Chunk>& todo, std::size_t& messages,
                const AttributeVisitor* visit) {
  const unsigned msg_flags_order = 0x04;  // v2: a creation order field follows the flags
  const std::size_t head = v2 ? 4 : 8;
  unsigned char h[8];
  for (std::uint64_t pos = c.begin;;) {
    if (pos + head > c.end || !raw_read(pos, h, head)) return;
    const unsigned type = v2 ? h[0] : static_cast<unsigned>(le_value(h, 2));
    const std::uint64_t size = v2 ? le_value(h + 1, 2) : le_value(h + 2, 2);
    const std::size_t full = head + ((v2 && (h[3] & msg_flags_order)) ? 2 : 0);
    if (pos + full + size > c.end || ++messages >= 65536) return;
    if (type == 0x0C) check_attribute(path, pos, pos + full, size, visit);
    if (type == 0x11 && size >= 2 * g_raw.sizeof_addr) check_symbol_table(path, pos + full);
    if (type == 0x10 && !follow_continuation(path, pos + full, size, v2, todo)) return;
    pos += full + size;
  }
}

// The header at `addr`, reached by `path` (named in a refusal), walked chunk by chunk;
// its attribute messages go to `visit` too. Without a visitor, a header already walked in
// this open is not walked again.
void check_header_at(const std::string& path, std::uint64_t addr, const AttributeVisitor* visit = nullptr) {
  if (!visit && g_raw.checked.count(addr) != 0) return;
  bool v2 = false;
  Chunk first{};
  if (first_chunk(path, addr, v2, first)) {
    std::vector<Chunk> todo{first};
    std::size_t chunks = 0, messages = 0;
    while (!todo.empty() && chunks < 1024 && messages < 65536) {
      const Chunk c = todo.back();
      todo.pop_back();
      ++chunks;
      walk_chunk(path, c, v2, todo, messages, visit);
    }
  }
  g_raw.checked.insert(addr);
}

// The header of the object a hard link `path` names, checked before libhdf5 loads it.
void check_header(hid_t loc, const std::string& path) {
  if (g_raw.path.empty()) return;
#if H5_VERSION_GE(1, 12, 0)
  H5L_info2_t info{};
  if (H5Lget_info2(loc, path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD) return;
  haddr_t addr = HADDR_UNDEF;
  if (H5VLnative_token_to_addr(loc, info.u.token, &addr) < 0) return;
#else
  H5L_info_t info{};
  if (H5Lget_info(loc, path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD) return;
  const haddr_t addr = info.u.address;
#endif
  if (addr == HADDR_UNDEF) return;
  check_header_at(path, static_cast<std::uint64_t>(addr));
}

[[noreturn]] void bad_string(const std::string& path, const std::string& name, const char* what) {
  fail(path + ": attribute '" + name + "': " + what + " (damaged file?)");
}

// One variable-length string of attribute `name` (its global heap ID: length, collection
// address, object index): the collection walked as libhdf5 walks it (finding H2).
void check_heap_string(const std::string& path, const std::string& name, const unsigned char* id) {
  const std::size_t sa = g_raw.sizeof_addr, ss = g_raw.sizeof_size;
  const std::uint64_t len = le_value(id, 4), coll = le_value(id + 4, sa), idx = le_value(id + 4 + sa, 4);
  if (len == 0 && coll == 0) return;  // an empty (null) string
  unsigned char h[24];
  if (!raw_read(coll, h, 8 + ss) || std::memcmp(h, "GCOL", 4) != 0)
    bad_string(path, name, "a string points to no global heap");
  const std::uint64_t csize = le_value(h + 8, ss);
  if (csize < 8 + ss || csize > g_raw.eof - coll)
    bad_string(path, name, "a global heap collection runs past the end of the file");
  const std::uint64_t end = coll + csize, objhdr = 8 + ss;
  bool found = false;
  std::uint64_t p = coll + 8 + ss;
  for (int guard = 0; p < end && guard < 100000; ++guard) {
    if (p + objhdr > end) break;  // the last bit is free space
    if (!raw_read(p, h, static_cast<std::size_t>(objhdr))) bad_string(path, name, "a global heap collection cannot be read");
    const std::uint64_t oidx = le_value(h, 2), osize = le_value(h + 8, ss);
    const std::uint64_t need = oidx > 0 ? objhdr + (osize + 7) / 8 * 8 : osize;
    if (need == 0 || osize > end - p || need > end - p) bad_string(path, name, "a global heap object runs past its collection");
    if (oidx == idx && oidx > 0) found = osize >= len;
    p += need;
  }
  if (!found) bad_string(path, name, "a string's global heap object is missing or too short");
}

// The address of an open object's header (HADDR_UNDEF: not known).
haddr_t header_address(hid_t obj) {
#if H5_VERSION_GE(1, 12, 0)
  (void)obj;
  return HADDR_UNDEF;  // (1.12's H5Oget_info3 gives a token; not built here)
#else
  H5O_info_t oi{};
  return H5Oget_info2(obj, &oi, H5O_INFO_BASIC) < 0 ? HADDR_UNDEF : oi.addr;
#endif
}

// Finding H2 (docs/fuzzing.md): libhdf5 1.10.8 reads a variable-length string from a
// global heap collection ("GCOL") trusting its object sizes: a damaged size is copied as
// is (out of bounds), and an object of size 0 loops its parser forever. Before a
// variable-length string attribute is read, its attribute message is found in the
// object's header (raw, as check_header reads it; the walk has checked that it holds its
// values), and every collection its strings point to is walked as libhdf5 will walk it:
// each object inside the collection, none of size 0, the string's object present and as
// long as the string.
void check_vlen_attribute(hid_t obj, const std::string& path, const std::string& name) {
  if (g_raw.path.empty()) return;
  const haddr_t addr = header_address(obj);
  if (addr == HADDR_UNDEF) return;
  const AttributeVisitor visit = [&](const AttributeMessage& a) {
    if (a.name != name || !a.counted || a.type_class != 9) return;  // not it, or not variable-length
    // Finding H12: the conversion buffer is the string's length times the base type's
    // size as the file gives it (0xE3000201 in one damaged file: a 30 GB malloc).
    if (a.vlen_base_size != 1)
      bad_string(path, name, "a variable-length string whose characters are not 1 byte each");
    for (std::uint64_t k = 0; k < a.count; ++k) check_heap_string(path, name, &a.bytes[a.values_at + k * a.value_size]);
  };
  check_header_at(path, static_cast<std::uint64_t>(addr), &visit);
}

// Does the object at absolute `path` exist (every link on the way, none dangling)? Each
// object's header is checked against the file (check_header) before libhdf5 loads it.
bool exists(hid_t loc, const std::string& path) {
  std::size_t pos = 1;
  for (;;) {
    const std::size_t slash = path.find('/', pos);
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    check_header(loc, prefix);
    if (H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

H5I_type_t kind_of(hid_t loc, const std::string& path) {
  check_header(loc, path);
  Hid o(H5Oopen(loc, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.ok()) fail(path + ": cannot be opened (damaged file?)");
  return H5Iget_type(o.get());
}

std::vector<hsize_t> dims_of(hid_t dset, const std::string& path) {
  Hid space(H5Dget_space(dset), H5Sclose);
  if (!space.ok()) fail(path + ": cannot read its dataspace (damaged file?)");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(path + ": cannot read its dataspace (damaged file?)");
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), d.data(), nullptr) < 0)
    fail(path + ": cannot read its dataspace (damaged file?)");
  return d;
}

// An integer or float type whose bit fields lie inside its bytes. libhdf5 1.10.8 trusts a
// stored type's precision, offset and float fields when it converts values: a damaged
// one made its conversion to double read past its buffer (SIGBUS in H5T__bit_copy from
// H5T__conv_i_f, finding H3 of fuzz_h5md, docs/fuzzing.md).
bool sane_numeric(hid_t t) { return forcescape::common::sane_hdf5_number_type(t); }

bool is_numeric(hid_t dset) {
  Hid t(H5Dget_type(dset), H5Tclose);
  return t.ok() && sane_numeric(t.get());
}

// A contiguous or compact dataset stores what its dataspace declares, inside the file (H7:
// a damaged contiguous layout sent libhdf5 1.10's H5D__contig_read to address 0). Chunked
// datasets go through their chunk index, which libhdf5 checks itself.
// Checked once per dataset, when open_element opens it (read_rows reads it per frame).
void check_storage(hid_t dset, const std::string& path) {
  Hid dcpl(H5Dget_create_plist(dset), H5Pclose);
  Hid type(H5Dget_type(dset), H5Tclose);
  Hid space(H5Dget_space(dset), H5Sclose);
  if (!dcpl.ok() || !type.ok() || !space.ok()) fail(path + ": cannot read its layout (damaged file?)");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout != H5D_CONTIGUOUS && layout != H5D_COMPACT) return;
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  const std::size_t tsize = H5Tget_size(type.get());
  if (n < 0 || tsize == 0) fail(path + ": a damaged dataspace or type");
  const long double need = static_cast<long double>(n) * static_cast<long double>(tsize);
  const hsize_t stored = H5Dget_storage_size(dset);
  if (static_cast<long double>(stored) < need)
    fail(path + ": declares " + std::to_string(n) + " values of " + std::to_string(tsize) + " bytes but stores " +
         std::to_string(stored) + " bytes (damaged file?)");
  if (layout != H5D_CONTIGUOUS) return;
  const haddr_t at = H5Dget_offset(dset);
  Hid file(H5Iget_file_id(dset), H5Fclose);
  hsize_t size = 0;
  if (at == HADDR_UNDEF || !file.ok() || H5Fget_filesize(file.get(), &size) < 0 || at > size ||
      static_cast<long double>(size - at) < need)
    fail(path + ": its data lies outside the file (damaged file?)");
}

// Reads `count` rows along dimension 0 from `first` (all of the other dimensions) as doubles.
void read_rows(hid_t dset, const std::string& path, const std::vector<hsize_t>& dims, hsize_t first,
               hsize_t count, std::vector<double>& out) {
  std::size_t per = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) per *= static_cast<std::size_t>(dims[k]);
  out.resize(static_cast<std::size_t>(count) * per);
  if (out.empty()) return;
  Hid file_space(H5Dget_space(dset), H5Sclose);
  if (!file_space.ok()) fail(path + ": cannot read its dataspace (damaged file?)");
  std::vector<hsize_t> start(dims.size(), 0), cnt = dims;
  if (!dims.empty()) start[0] = first, cnt[0] = count;
  Hid mem_space;
  if (dims.empty()) {
    mem_space = Hid(H5Screate(H5S_SCALAR), H5Sclose);
  } else {
    if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr) < 0)
      fail(path + ": cannot select rows (damaged file?)");
    mem_space = Hid(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), H5Sclose);
  }
  if (H5Dread(dset, H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT, out.data()) < 0)
    fail(path + ": cannot be read as numbers (damaged file?)");
}

// A numeric attribute as doubles (empty: absent).
std::vector<double> num_attr(hid_t obj, const char* name, const std::string& path) {
  if (H5Aexists(obj, name) <= 0) return {};
  Hid a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Hid space(a.ok() ? H5Aget_space(a.get()) : H5I_INVALID_HID, H5Sclose);
  Hid type(a.ok() ? H5Aget_type(a.get()) : H5I_INVALID_HID, H5Tclose);
  if (!space.ok() || !type.ok()) fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
  const H5T_class_t c = H5Tget_class(type.get());
  if (c != H5T_INTEGER && c != H5T_FLOAT) fail(path + ": attribute '" + name + "' is not a number");
  if (!sane_numeric(type.get())) fail(path + ": attribute '" + name + "': a damaged number type");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  // No more values than the attribute stores (a damaged dataspace can declare 2^40).
  if (n > 0 && static_cast<hsize_t>(n) > H5Aget_storage_size(a.get()) / H5Tget_size(type.get()))
    fail(path + ": attribute '" + name + "' declares " + std::to_string(n) + " values, more than it stores (damaged file?)");
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!v.empty() && H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
    fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
  return v;
}

// A string (or string array) attribute; fixed-length or variable-length strings.
std::vector<std::string> str_attr(hid_t obj, const char* name, const std::string& path) {
  if (H5Aexists(obj, name) <= 0) return {};
  Hid a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Hid space(a.ok() ? H5Aget_space(a.get()) : H5I_INVALID_HID, H5Sclose);
  Hid type(a.ok() ? H5Aget_type(a.get()) : H5I_INVALID_HID, H5Tclose);
  if (!space.ok() || !type.ok()) fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
  if (H5Tget_class(type.get()) != H5T_STRING) fail(path + ": attribute '" + name + "' is not a string");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
  std::vector<std::string> out;
  if (H5Tis_variable_str(type.get()) > 0) {
    check_vlen_attribute(obj, path, name);  // H2: the global heap, before libhdf5 reads it
    Hid mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // h5py writes UTF-8: no conversion to ASCII
    std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
    if (n > 0 && H5Aread(a.get(), mem.get(), p.data()) < 0)
      fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
    for (char* s : p) out.emplace_back(s ? s : "");
    if (n > 0) H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, p.data());
  } else {
    const std::size_t len = H5Tget_size(type.get());
    if (len == 0) fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
    std::vector<char> buf(static_cast<std::size_t>(n) * len + 1, '\0');
    if (n > 0 && H5Aread(a.get(), type.get(), buf.data()) < 0)
      fail(path + ": attribute '" + name + "' cannot be read (damaged file?)");
    for (hssize_t k = 0; k < n; ++k) {
      const char* s = buf.data() + static_cast<std::size_t>(k) * len;
      out.emplace_back(s, strnlen(s, len));
    }
  }
  return out;
}

double g_max_bytes = 0;  // H5mdRequest::max_bytes of the file being opened (reads are serial)

// Refuses `values` doubles above the budget before they are allocated.
void check_budget(const std::string& path, const std::vector<hsize_t>& dims, bool timed) {
  if (g_max_bytes <= 0) return;
  double n = 1;
  for (std::size_t k = timed ? 1 : 0; k < dims.size(); ++k) n *= static_cast<double>(dims[k]);
  if (n * 8 > g_max_bytes)
    fail("budget: " + path + ": " + shape_text(dims) + (timed ? ", a sample of " : ", ") +
         num_text(n) + " values (" + num_text(std::floor(n * 8 / 1e6)) +
         " MB) is above the memory budget (--memory-budget)");
}

// An H5MD element: a dataset (fixed in time) or a time-dependent group {step, time, value}.
struct Element {
  std::string path;
  Hid value;
  std::vector<hsize_t> dims;   // of value
  bool timed = false;
  std::vector<std::int64_t> steps;  // timed: one per sample, strictly increasing
  std::vector<double> fixed;        // !timed: the whole dataset

  // Index of the sample at `step`, or -1.
  long long at(std::int64_t step) const {
    const auto it = std::lower_bound(steps.begin(), steps.end(), step);
    return it != steps.end() && *it == step ? static_cast<long long>(it - steps.begin()) : -1;
  }
  // The data of sample `t` (timed) or the fixed data, per-sample rank = dims.size() - timed.
  void sample(long long t, std::vector<double>& out) const {
    if (!timed) {
      out = fixed;
      return;
    }
    read_rows(value.get(), path + "/value", dims, static_cast<hsize_t>(t), 1, out);
  }
  std::vector<hsize_t> sample_dims() const {
    return timed ? std::vector<hsize_t>(dims.begin() + 1, dims.end()) : dims;
  }
};

Element open_element(hid_t file, const std::string& path) {
  Element e;
  e.path = path;
  const H5I_type_t k = kind_of(file, path);
  if (k == H5I_DATASET) {
    e.value = Hid(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!e.value.ok()) fail(path + ": cannot be opened (damaged file?)");
    if (!is_numeric(e.value.get())) fail(path + ": not a numeric dataset");
    e.dims = dims_of(e.value.get(), path);
    check_budget(path, e.dims, false);
    check_storage(e.value.get(), path);
    read_rows(e.value.get(), path, e.dims, 0, e.dims.empty() ? 1 : e.dims[0], e.fixed);
    return e;
  }
  if (k != H5I_GROUP) fail(path + ": neither a dataset nor a time-dependent group");
  e.timed = true;
  const std::string vpath = path + "/value", spath = path + "/step";
  if (!exists(file, vpath)) fail(path + ": time-dependent group without 'value' (H5MD 1.1)");
  if (!exists(file, spath)) fail(path + ": time-dependent group without 'step' (H5MD 1.1)");
  if (kind_of(file, vpath) != H5I_DATASET) fail(vpath + ": not a dataset");
  e.value = Hid(H5Dopen2(file, vpath.c_str(), H5P_DEFAULT), H5Dclose);
  if (!e.value.ok()) fail(vpath + ": cannot be opened (damaged file?)");
  if (!is_numeric(e.value.get())) fail(vpath + ": not a numeric dataset");
  e.dims = dims_of(e.value.get(), vpath);
  if (e.dims.empty()) fail(vpath + ": a scalar (a time series needs a first dimension, one row a sample)");
  check_budget(vpath, e.dims, true);
  check_storage(e.value.get(), vpath);
  const hsize_t T = e.dims[0];
  check_budget(spath, {T}, false);
  if (kind_of(file, spath) != H5I_DATASET) fail(spath + ": not a dataset");
  Hid step(H5Dopen2(file, spath.c_str(), H5P_DEFAULT), H5Dclose);
  if (!step.ok()) fail(spath + ": cannot be opened (damaged file?)");
  Hid st(H5Dget_type(step.get()), H5Tclose);
  if (!st.ok() || H5Tget_class(st.get()) != H5T_INTEGER) fail(spath + ": not an integer dataset (H5MD 1.1: Integer)");
  if (!sane_numeric(st.get())) fail(spath + ": a damaged number type");  // H3 (a 1.6 GB type size)
  const std::vector<hsize_t> sd = dims_of(step.get(), spath);
  check_storage(step.get(), spath);
  std::vector<double> raw;
  if (sd.empty()) {  // a fixed increment (proposal 100), offset attribute default 0
    read_rows(step.get(), spath, sd, 0, 1, raw);
    const std::vector<double> off = num_attr(step.get(), "offset", spath);
    if (!(raw[0] > 0)) fail(spath + ": the step increment " + num_text(raw[0]) + " is not positive");
    const double o = off.empty() ? 0.0 : off[0];
    for (hsize_t t = 0; t < T; ++t) {
      const double v = o + raw[0] * static_cast<double>(t);
      if (!(std::fabs(v) < 9e18)) fail(spath + ": step " + num_text(v) + " is out of range");
      e.steps.push_back(static_cast<std::int64_t>(v));
    }
  } else {
    if (sd.size() != 1 || sd[0] != T)
      fail(spath + ": " + shape_text(sd) + ", its value has " + std::to_string(T) + " samples (expected [" +
           std::to_string(T) + "] or a scalar increment)");
    read_rows(step.get(), spath, sd, 0, T, raw);
    for (double v : raw) {
      // (a cast of 1.8e20 is undefined: finding H4 of fuzz_h5md)
      if (!(std::fabs(v) < 9e18)) fail(spath + ": step " + num_text(v) + " is out of range");
      e.steps.push_back(static_cast<std::int64_t>(v));
    }
  }
  for (std::size_t t = 1; t < e.steps.size(); ++t)
    if (e.steps[t] <= e.steps[t - 1])
      fail(spath + ": step " + std::to_string(e.steps[t]) + " (sample " + std::to_string(t) + ") after step " +
           std::to_string(e.steps[t - 1]) + ": steps must increase");
  return e;
}

struct File {
  Hid file;
  std::string group_path;  // /particles/<group>
  int dim = 3;
  Box box;
  Element position;
  std::vector<std::pair<std::string, Element>> per_particle;  // column base name, element
  Element edges;
  bool has_offset = false;
  Element offset;
  bool has_pairs = false;
  Element pairs;
  std::vector<std::pair<std::string, Element>> per_contact;  // column base name, element
  std::vector<double> buf, idbuf, pairbuf;
};

// The file opened by libhdf5 (its superblock read), or the reason it cannot be.
void open_hdf5(File& f, const std::string& path) {
#if H5_VERSION_GE(1, 12, 0)
  const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
  if (is_hdf5 <= 0) fail("not an HDF5 file (or damaged: its superblock cannot be read)");
  f.file = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.file.ok()) fail("cannot be opened as an HDF5 file (damaged or truncated?)");
}

// What check_header needs: the file's size, base address and address/length widths (no
// checks when libhdf5 cannot tell them).
void start_header_checks(hid_t h, const std::string& path) {
  g_raw = RawFile{};
  Hid fcpl(H5Fget_create_plist(h), H5Pclose);
  hsize_t userblock = 0;
  std::size_t sa = 0, ss = 0;
  hsize_t size = 0;
  if (!(fcpl.ok() && H5Pget_userblock(fcpl.get(), &userblock) >= 0 && H5Pget_sizes(fcpl.get(), &sa, &ss) >= 0 &&
        H5Fget_filesize(h, &size) >= 0 && size >= userblock && sa >= 2 && sa <= 8 && ss >= 2 && ss <= 8))
    return;
  // Nothing of a valid file lies past its end of allocation (the superblock's EOA;
  // libhdf5 calls addresses above it temporary space): the smaller of the two bounds.
  // (Both relative to the base address, after the user block: H5FD_get_eoa.)
  haddr_t eoa = 0;
  std::uint64_t eof = size - userblock;
  if (H5Fget_eoa(h, &eoa) >= 0 && eoa != HADDR_UNDEF && eoa < eof) eof = eoa;
  g_raw.path = path, g_raw.eof = eof, g_raw.base = userblock, g_raw.sizeof_addr = sa, g_raw.sizeof_size = ss;
  g_raw.in.open(path, std::ios::binary);
  // The root group's own header (finding H11): libhdf5 reads its symbol table's local
  // heap at the first link lookup (H5Lexists of /h5md), before exists() has checked any
  // header; a heap declaring 8.5e18 bytes was then allocated as declared.
  const haddr_t root = header_address(h);
  if (root != HADDR_UNDEF) check_header_at("/", static_cast<std::uint64_t>(root));
}

void check_h5md_version(hid_t h) {
  if (!exists(h, "/h5md") || kind_of(h, "/h5md") != H5I_GROUP)
    fail("not an H5MD file: no /h5md group (H5MD 1.1 requires it, with a version attribute)");
  Hid g(H5Gopen2(h, "/h5md", H5P_DEFAULT), H5Gclose);
  const std::vector<double> v = g.ok() ? num_attr(g.get(), "version", "/h5md") : std::vector<double>{};
  if (v.size() != 2) fail("/h5md: no version attribute Integer[2] (H5MD 1.1 requires it)");
  if (v[0] != 1) fail("/h5md: version " + num_text(v[0]) + "." + num_text(v[1]) + " (this reader knows H5MD 1.x)");
}

// Calls `each` with the name of every link of the open group `g` (at `path`), in name
// order, one at a time (each may open what the name names before the next is read).
void for_each_link(hid_t g, const std::string& path, const std::function<void(const std::string&)>& each) {
  H5G_info_t info{};
  if (H5Gget_info(g, &info) < 0) fail(path + ": cannot be read (damaged file?)");
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t n = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (n < 0) fail(path + ": cannot be read (damaged file?)");
    std::string name(static_cast<std::size_t>(n), '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), static_cast<std::size_t>(n) + 1,
                       H5P_DEFAULT);
    each(name);
  }
}

// The particles group to read: `wanted`, or the only group under /particles.
std::string particles_group(hid_t h, const std::string& wanted) {
  if (!exists(h, "/particles") || kind_of(h, "/particles") != H5I_GROUP) fail("no /particles group");
  if (!wanted.empty()) return wanted;
  Hid g(H5Gopen2(h, "/particles", H5P_DEFAULT), H5Gclose);
  if (!g.ok()) fail("/particles: cannot be read (damaged file?)");
  std::vector<std::string> names;
  for_each_link(g.get(), "/particles", [&](const std::string& name) { names.push_back(name); });
  if (names.empty()) fail("/particles: no particles group");
  if (names.size() > 1) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    fail("/particles has " + std::to_string(names.size()) + " groups (" + list + "): say which (--h5md-group, dem.h5md_group)");
  }
  return names[0];
}

// The box (mandatory in H5MD 1.1): its dimension and boundary attributes, its edges and
// (optional) offset elements.
void open_box(hid_t h, File& f) {
  const std::string& gp = f.group_path;
  const std::string bp = gp + "/box";
  if (!exists(h, bp) || kind_of(h, bp) != H5I_GROUP) fail(gp + ": no box group (H5MD 1.1 requires one)");
  {
    Hid b(H5Gopen2(h, bp.c_str(), H5P_DEFAULT), H5Gclose);
    if (!b.ok()) fail(bp + ": cannot be opened (damaged file?)");
    const std::vector<double> d = num_attr(b.get(), "dimension", bp);
    if (d.size() != 1 || (d[0] != 2 && d[0] != 3)) fail(bp + ": attribute 'dimension' must be 2 or 3");
    f.dim = static_cast<int>(d[0]);
    const std::vector<std::string> bd = str_attr(b.get(), "boundary", bp);
    if (bd.size() != static_cast<std::size_t>(f.dim))
      fail(bp + ": attribute 'boundary' must hold " + std::to_string(f.dim) + " strings (periodic or none)");
    for (int k = 0; k < f.dim; ++k) {
      if (bd[static_cast<std::size_t>(k)] == "periodic") f.box.periodic[static_cast<std::size_t>(k)] = true;
      else if (bd[static_cast<std::size_t>(k)] != "none")
        fail(bp + ": boundary '" + bd[static_cast<std::size_t>(k)] + "' (periodic or none)");
    }
  }
  if (!exists(h, bp + "/edges")) fail(bp + ": no edges (H5MD 1.1 requires them)");
  f.edges = open_element(h, bp + "/edges");
  const std::vector<hsize_t> ed = f.edges.sample_dims();
  const hsize_t D = static_cast<hsize_t>(f.dim);
  if (!(ed == std::vector<hsize_t>{D} || ed == std::vector<hsize_t>{D, D}))
    fail(f.edges.path + ": " + shape_text(ed) + " per sample (expected [" + std::to_string(D) + "] or [" +
         std::to_string(D) + "][" + std::to_string(D) + "])");
  if (exists(h, bp + "/offset")) {
    f.has_offset = true;
    f.offset = open_element(h, bp + "/offset");
    if (f.offset.sample_dims() != std::vector<hsize_t>{static_cast<hsize_t>(f.dim)})
      fail(f.offset.path + ": " + shape_text(f.offset.sample_dims()) + " per sample (expected [" +
           std::to_string(f.dim) + "])");
  }
}

// Positions: the frames. Returns N, the particle rows of a sample.
hsize_t open_position(hid_t h, File& f, H5mdLayout& out) {
  const std::string& gp = f.group_path;
  if (!exists(h, gp + "/position")) fail(gp + ": no position element");
  f.position = open_element(h, gp + "/position");
  const std::vector<hsize_t> pd = f.position.sample_dims();
  if (pd.size() != 2 || pd[1] != static_cast<hsize_t>(f.dim))
    fail(f.position.path + (f.position.timed ? "/value: " : ": ") + shape_text(f.position.dims) +
         " (expected " + (f.position.timed ? "[T]" : "") + "[N][" + std::to_string(f.dim) +
         "], D = the box's dimension " + std::to_string(f.dim) + ")");
  out.steps = f.position.timed ? f.position.steps : std::vector<std::int64_t>{0};
  return pd[0];
}

// Other per-particle elements: [N] scalars or [N][D] vectors.
void open_per_particle(hid_t h, File& f, hsize_t N) {
  struct Wanted {
    const char* name;
    const char* column;  // base column name: a vector gets x, y, z appended
    bool vector;
  };
  const Wanted wanted[] = {{"id", "id", false},           {"species", "type", false},
                           {"velocity", "v", true},        {"mass", "mass", false},
                           {"radius", "radius", false},    {"diameter", "diameter", false}};
  for (const Wanted& w : wanted) {
    const std::string p = f.group_path + "/" + w.name;
    if (!exists(h, p)) continue;
    Element e = open_element(h, p);
    const std::vector<hsize_t> sd = e.sample_dims();
    const bool good = w.vector ? sd == std::vector<hsize_t>{N, static_cast<hsize_t>(f.dim)}
                               : (sd == std::vector<hsize_t>{N} || sd == std::vector<hsize_t>{N, 1});
    if (!good)
      fail(p + (e.timed ? "/value: " : ": ") + shape_text(e.dims) + " (expected " + (e.timed ? "[T]" : "") + "[" +
           std::to_string(N) + "]" + (w.vector ? "[" + std::to_string(f.dim) + "]" : "") + ", N from position)");
    f.per_particle.emplace_back(w.column, std::move(e));
  }
}

// The contact pairs, /connectivity/<name>: [M][2] integer particle rows per sample.
// Returns M.
hsize_t open_pairs(hid_t h, File& f, const std::string& name) {
  const std::string cp = "/connectivity/" + name;
  if (!exists(h, cp))
    fail("no " + cp + " (the contact pairs, H5MD 1.1 connectivity; name another with --h5md-contacts / "
         "dem.h5md_contacts, or detect the contacts from geometry)");
  f.has_pairs = true;
  f.pairs = open_element(h, cp);
  const std::vector<hsize_t> sd = f.pairs.sample_dims();
  if (sd.size() != 2 || sd[1] != 2)
    fail(cp + (f.pairs.timed ? "/value: " : ": ") + shape_text(f.pairs.dims) + " (expected " +
         (f.pairs.timed ? "[T]" : "") + "[M][2]: pairs of particle rows)");
  Hid v(H5Dget_type(f.pairs.value.get()), H5Tclose);
  if (!v.ok() || H5Tget_class(v.get()) != H5T_INTEGER)
    fail(cp + (f.pairs.timed ? "/value" : "") + ": not an integer dataset (pairs of particle rows)");
  return sd[0];
}

// The per-contact quantities, /observables/<name>/<q>: [M] or [M][D] per sample, row m
// for pair m (the group is optional).
void open_contact_quantities(hid_t h, File& f, const std::string& name, hsize_t M) {
  const std::string op = "/observables/" + name;
  if (!exists(h, op)) return;
  if (kind_of(h, op) != H5I_GROUP) fail(op + ": not a group (one element per contact quantity)");
  Hid g(H5Gopen2(h, op.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) fail(op + ": cannot be read (damaged file?)");
  for_each_link(g.get(), op, [&](const std::string& q) {
    Element e = open_element(h, op + "/" + q);
    const std::vector<hsize_t> qd = e.sample_dims();
    if (qd.empty() || qd[0] != M || qd.size() > 2 || (qd.size() == 2 && (qd[1] < 1 || qd[1] > 3)))
      fail(e.path + (e.timed ? "/value: " : ": ") + shape_text(e.dims) + " (expected " + (e.timed ? "[T]" : "") +
           "[" + std::to_string(M) + "] or " + (e.timed ? "[T]" : "") + "[" + std::to_string(M) +
           "][D], M from /connectivity/" + name + ")");
    f.per_contact.emplace_back(q, std::move(e));
  });
}

void* open(const std::string& path, const H5mdRequest& req, H5mdLayout& out) {
  static const Silence silence;
  struct RawScope {  // the raw reads' file, open while this open() runs
    ~RawScope() { g_raw = RawFile{}; }
  } raw_scope;
  g_max_bytes = req.max_bytes;
  auto f = std::make_unique<File>();
  open_hdf5(*f, path);
  const hid_t h = f->file.get();
  start_header_checks(h, path);
  check_h5md_version(h);
  const std::string group = particles_group(h, req.group);
  f->group_path = "/particles/" + group;
  if (!exists(h, f->group_path) || kind_of(h, f->group_path) != H5I_GROUP) fail("no particles group " + f->group_path);
  open_box(h, *f);
  const hsize_t N = open_position(h, *f, out);
  open_per_particle(h, *f, N);
  out.contacts.clear();
  if (req.need_contacts) {
    const std::string name = req.contacts.empty() ? "contacts" : req.contacts;
    const hsize_t M = open_pairs(h, *f, name);
    open_contact_quantities(h, *f, name, M);
    out.contacts = name;
  }
  out.group = group;
  out.dimension = f->dim;
  return f.release();
}

void close(void* handle) noexcept { delete static_cast<File*>(handle); }

// The sample of `e` at `step` into out; "" or the reason it has none.
std::string sample_at(const Element& e, std::int64_t step, std::vector<double>& out) {
  long long t = 0;
  if (e.timed && (t = e.at(step)) < 0)
    return "step " + std::to_string(step) + ": " + e.path + " has no sample at this step";
  e.sample(t, out);
  return "";
}

// The box at `step` (orthogonal: edges [D] or a diagonal [D][D], lower corner the offset
// or 0); "" or the reason a sample is missing.
std::string read_box(File& f, std::int64_t step, Box& box) {
  const std::string at = "step " + std::to_string(step) + ": ";
  std::string why;
  if (!(why = sample_at(f.edges, step, f.buf)).empty()) return why;
  box = f.box;
  std::vector<double> lo(3, 0.0);
  if (f.has_offset) {
    std::vector<double> o;
    if (!(why = sample_at(f.offset, step, o)).empty()) return why;
    for (int d = 0; d < f.dim; ++d) lo[static_cast<std::size_t>(d)] = o[static_cast<std::size_t>(d)];
  }
  const bool square = f.buf.size() == static_cast<std::size_t>(f.dim * f.dim);
  for (int d = 0; d < f.dim; ++d) {
    double edge = f.buf[static_cast<std::size_t>(square ? d * f.dim + d : d)];
    if (square)
      for (int e = 0; e < f.dim; ++e)
        if (e != d && f.buf[static_cast<std::size_t>(d * f.dim + e)] != 0)
          fail(at + f.edges.path + ": a triclinic box (off-diagonal edge vectors); only orthogonal boxes are read");
    if (!(std::isfinite(edge) && edge > 0))
      fail(at + f.edges.path + ": edge " + std::to_string(d + 1) + " is not a positive number");
    box.lo[d] = lo[static_cast<std::size_t>(d)];
    box.hi[d] = box.lo[d] + edge;
  }
  return "";
}

const char* const kAxes[3] = {"x", "y", "z"};

// What the contacts need of a frame's particle rows.
struct Rows {
  std::size_t n = 0;                         // rows in the sample (the id -1 ones too)
  const std::vector<double>* ids = nullptr;  // each row's id (none: no id element, a row's id is its index)
};

// The particle rows of frame `k`: id, x, y, (z), then the other elements; rows whose id
// is -1 (H5MD's fill value) left out.
std::string read_particles(File& f, std::size_t k, std::int64_t step, const Box& box, DumpFrame& fa, Rows& rows) {
  fa.kind = DumpKind::atoms;
  fa.timestep = step;
  fa.box = box;
  fa.columns.clear();
  fa.columns.push_back("id");
  for (int d = 0; d < f.dim; ++d) fa.columns.push_back(kAxes[d]);
  std::vector<std::vector<double>> data(f.per_particle.size());
  const Element* id_el = nullptr;
  std::size_t id_k = 0;
  std::string why;
  for (std::size_t e = 0; e < f.per_particle.size(); ++e) {
    const auto& [name, el] = f.per_particle[e];
    if (!(why = sample_at(el, step, data[e])).empty()) return why;
    if (name == "id") {
      id_el = &el, id_k = e;
      continue;
    }
    if (name == "v") {
      for (int d = 0; d < f.dim; ++d) fa.columns.push_back(std::string("v") + kAxes[d]);
    } else {
      fa.columns.push_back(name);
    }
  }
  std::vector<double> pos;
  f.position.sample(f.position.timed ? static_cast<long long>(k) : 0, pos);
  const std::size_t N = pos.size() / static_cast<std::size_t>(f.dim);
  fa.values.clear();
  fa.rows = 0;
  for (std::size_t r = 0; r < N; ++r) {
    const double id = id_el ? data[id_k][r] : static_cast<double>(r);
    if (id == -1) continue;  // H5MD's fill value: no particle in this row
    fa.values.push_back(id);
    for (int d = 0; d < f.dim; ++d) fa.values.push_back(pos[r * static_cast<std::size_t>(f.dim) + static_cast<std::size_t>(d)]);
    for (std::size_t e = 0; e < f.per_particle.size(); ++e) {
      if (e == id_k && id_el) continue;
      const std::vector<double>& v = data[e];
      const std::size_t per = v.size() / N;
      for (std::size_t c = 0; c < per; ++c) fa.values.push_back(v[r * per + c]);
    }
    ++fa.rows;
  }
  rows.n = N;
  if (id_el) {
    f.idbuf = std::move(data[id_k]);
    rows.ids = &f.idbuf;
  }
  return "";
}

// The contacts of `step`: id1, id2 (particle rows turned into ids), then the observables.
// Left with no columns and no rows when the file's contacts are not read.
std::string read_contacts(File& f, std::int64_t step, const Box& box, const Rows& rows, DumpFrame& fc) {
  fc.kind = DumpKind::local;
  fc.timestep = step;
  fc.box = box;
  fc.columns.clear();
  fc.values.clear();
  fc.rows = 0;
  if (!f.has_pairs) return "";
  fc.columns = {"id1", "id2"};
  std::string why;
  if (!(why = sample_at(f.pairs, step, f.pairbuf)).empty()) return why;
  std::vector<std::vector<double>> q(f.per_contact.size());
  for (std::size_t e = 0; e < f.per_contact.size(); ++e) {
    const auto& [name, el] = f.per_contact[e];
    if (!(why = sample_at(el, step, q[e])).empty()) return why;
    const std::vector<hsize_t> qd = el.sample_dims();
    if (qd.size() == 1) fc.columns.push_back(name);
    else
      for (hsize_t d = 0; d < qd[1]; ++d) fc.columns.push_back(name + kAxes[d]);
  }
  const std::string at = "step " + std::to_string(step) + ": ";
  const std::size_t M = f.pairbuf.size() / 2;
  const std::string pairs_path = f.pairs.path + (f.pairs.timed ? "/value" : "");
  const std::size_t N = rows.n;
  const std::vector<double>* ids = rows.ids;
  for (std::size_t m = 0; m < M; ++m) {
    const double a = f.pairbuf[2 * m], b = f.pairbuf[2 * m + 1];
    if (a == -1 || b == -1) continue;  // unused row (H5MD's fill value)
    for (const double r : {a, b}) {
      if (!(r >= 0 && r < static_cast<double>(N)))
        fail(at + pairs_path + ": pair " + std::to_string(m) + " names particle row " +
             num_text(r) + " (the group has rows 0.." + std::to_string(N - 1) + ")");
      const std::size_t ri = static_cast<std::size_t>(r);
      if (ids && (*ids)[ri] == -1)
        fail(at + pairs_path + ": pair " + std::to_string(m) + " names particle row " + std::to_string(ri) +
             ", which holds no particle at this step (id -1)");
      fc.values.push_back(ids ? (*ids)[ri] : r);
    }
    for (std::size_t e = 0; e < q.size(); ++e) {
      const std::size_t per = q[e].size() / M;
      for (std::size_t c = 0; c < per; ++c) fc.values.push_back(q[e][m * per + c]);
    }
    ++fc.rows;
  }
  return "";
}

std::string read(void* handle, std::size_t k, DumpFrame& fa, DumpFrame& fc) {
  File& f = *static_cast<File*>(handle);
  const std::int64_t step = f.position.timed ? f.position.steps[k] : 0;
  Box box;
  Rows rows;
  std::string why;
  if (!(why = read_box(f, step, box)).empty()) return why;
  if (!(why = read_particles(f, k, step, box, fa, rows)).empty()) return why;
  return read_contacts(f, step, box, rows, fc);
}

const H5mdV1 kTable = {forcescape::dem::detail::kH5mdAbi, sizeof(H5mdV1), open, close, read};

}  // namespace

extern "C" __attribute__((visibility("default"))) const H5mdV1* forcescape_h5md_v1() { return &kTable; }
