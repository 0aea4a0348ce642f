// The ROS 1 bag reader (axxb/io/rosbag.h). Every length read from the file is checked against
// the bytes left in its buffer before anything is taken or allocated, so a bad or truncated bag
// is a ParseError naming the byte, never a crash or a huge allocation. The poses it finds are
// written as TUM rows in memory ("secs.nsecs" stamps, %.17g numbers) and parsed with
// parse_pose_text, as rostopic.cc does, so the pose reader's checks and repairs apply and the
// stamps are the doubles scripts/rosbag_to_tum.py's TUM files give.
#include "axxb/io/rosbag.h"

#include <bzlib.h>
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "axxb/io/file.h"
#include "derived_rows.h"

namespace axxb::io {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::string_view kMagicPrefix = "#ROSBAG V";
// Record op codes of the format 2.0.
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr std::uint32_t kChunkInfoVersion = 1;
constexpr std::uint32_t kNanosecondsPerSecond = 1000000000;
// Bytes of the u32 length before every header, field, data block and string.
constexpr std::uint64_t kLengthBytes = 4;
// A decompression buffer starts at this many bytes per compressed byte (at least
// kMinDecompressBuffer) and doubles up to the chunk's stated size: memory follows the bytes
// that really come out, not what a corrupt size field claims.
constexpr std::uint64_t kInitialExpansion = 4;
constexpr std::uint64_t kMinDecompressBuffer = 64 * 1024;
// Serialized sizes (bytes) of the fixed parts of the messages.
constexpr std::size_t kPoseBytes = 7 * 8;         // geometry_msgs/Pose or Transform
constexpr std::size_t kCovarianceBytes = 36 * 8;  // float64[36]
constexpr std::size_t kTwistBytes = 6 * 8;        // geometry_msgs/Twist
constexpr std::size_t kMinTransformBytes = 76;    // TransformStamped with empty strings
constexpr std::size_t kQuotedBytes = 40;          // quoted names in messages are cut here

enum class MsgKind { kPoseStamped, kPoseWithCovarianceStamped, kTransformStamped, kOdometry, kTf };
struct MsgType {
  const char* name;
  const char* md5sum;  // of the ROS 1 definition, as genpy computes it
  MsgKind kind;
};
// The first four are the pose types a topic source may have; the last two are tf's.
constexpr std::array<MsgType, 6> kTypes = {{
    {"geometry_msgs/PoseStamped", "d3812c3cbc69362b77dc0b19b345f8f5", MsgKind::kPoseStamped},
    {"geometry_msgs/PoseWithCovarianceStamped", "953b798c0f514ff060a53a3498ce6246",
     MsgKind::kPoseWithCovarianceStamped},
    {"geometry_msgs/TransformStamped", "b5764a33bfeb3588febc2682852579b0",
     MsgKind::kTransformStamped},
    {"nav_msgs/Odometry", "cd5e73d190d741a2f92e81eda573aca7", MsgKind::kOdometry},
    {"tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec", MsgKind::kTf},
    {"tf/tfMessage", "94810edda583a504dfda3829e70d7eec", MsgKind::kTf},
}};
constexpr std::size_t kPoseTypeCount = 4;
const char* const kTfTopics[] = {"/tf", "/tf_static", "tf", "tf_static"};

std::string quoted(std::string_view s) {
  if (s.size() <= kQuotedBytes) return "'" + std::string(s) + "'";
  return "'" + std::string(s.substr(0, kQuotedBytes)) + "...' (" + std::to_string(s.size()) +
         " bytes)";
}

// Where a buffer's bytes are, for messages: the file itself (byte `base` onwards) or the
// decompressed contents of the chunk record at byte `chunk`.
struct Origin {
  const std::string* path;
  std::uint64_t base = 0;
  bool in_chunk = false;
  std::uint64_t chunk = 0;
  std::string at(std::uint64_t pos) const {
    if (!in_chunk) return "byte " + std::to_string(base + pos);
    return "byte " + std::to_string(base + pos) + " of the decompressed chunk at byte " +
           std::to_string(chunk);
  }
};

// Little-endian reads from a buffer that never run past its end.
class Cursor {
 public:
  Cursor(std::string_view data, Origin origin) : data_(data), origin_(std::move(origin)) {}
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return data_.size() - pos_; }
  [[noreturn]] void fail(const std::string& reason, std::size_t pos) const {
    throw ParseError(*origin_.path, 0, origin_.at(pos) + ": " + reason);
  }
  [[noreturn]] void fail(const std::string& reason) const { fail(reason, pos_); }
  std::string_view take(std::uint64_t n, const char* what) {
    if (n > left()) {
      fail(std::string(what) + " needs " + std::to_string(n) + " bytes, " + std::to_string(left()) +
           " left (truncated or corrupt bag)");
    }
    const std::string_view out = data_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  // The next n bytes as a cursor of their own (positions in messages stay this buffer's).
  Cursor sub(std::uint64_t n, const char* what) {
    const std::size_t start = pos_;
    const std::string_view bytes = take(n, what);
    Origin o = origin_;
    o.base += start;
    return Cursor(bytes, o);
  }
  std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(le(take(4, what))); }
  std::uint64_t u64(const char* what) { return le(take(8, what)); }
  double f64(const char* what) {
    const std::uint64_t bits = u64(what);
    double x;
    std::memcpy(&x, &bits, sizeof x);
    return x;
  }
  std::string_view str(const char* what) { return take(length(what), what); }
  // A u32 length that must fit in the bytes after it; a failure names the length's own byte.
  std::uint32_t length(const char* what) {
    const std::size_t at = pos_;
    const std::uint32_t n = u32(what);
    if (n > left()) {
      fail(std::string(what) + " of " + std::to_string(n) + " bytes runs past the " +
               std::to_string(left()) + " bytes left (truncated or corrupt bag)",
           at);
    }
    return n;
  }
  static std::uint64_t le(std::string_view b) {
    std::uint64_t v = 0;
    for (std::size_t k = b.size(); k-- > 0;) v = v << 8 | static_cast<unsigned char>(b[k]);
    return v;
  }

 private:
  std::string_view data_;
  Origin origin_;
  std::size_t pos_ = 0;
};

// "name=value" fields of a record header or a connection header.
using Fields = std::map<std::string_view, std::string_view>;

Fields parse_fields(Cursor c) {
  Fields f;
  while (c.left() > 0) {
    const std::size_t at = c.pos();
    const std::string_view field = c.str("header field");
    const std::size_t eq = field.find('=');
    if (eq == std::string_view::npos) c.fail("header field " + quoted(field) + " has no '='", at);
    f[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return f;
}

struct Record {
  std::uint8_t op = 0;
  Fields fields;
  Cursor header;
  Cursor data;
  std::size_t start;
};

Record next_record(Cursor& c) {
  const std::size_t start = c.pos();
  Cursor header = c.sub(c.length("record header"), "record header");
  Cursor data = c.sub(c.length("record data"), "record data");
  Fields fields = parse_fields(header);
  const auto op = fields.find("op");
  if (op == fields.end() || op->second.size() != 1) {
    c.fail("record without a one-byte op field", start);
  }
  return Record{static_cast<std::uint8_t>(op->second[0]), std::move(fields), header, data, start};
}

std::uint64_t int_field(const Record& r, const char* name, std::size_t bytes) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end() || it->second.size() != bytes) {
    r.header.fail("record (op " + std::to_string(r.op) + ") without a " + std::to_string(bytes) +
                      "-byte " + name + " field",
                  0);
  }
  return Cursor::le(it->second);
}

std::string_view text_field(const Fields& f, const char* name, const Cursor& where) {
  const auto it = f.find(name);
  if (it == f.end()) where.fail(std::string("no ") + name + " field", 0);
  return it->second;
}

// The bag, read by offset (pread): only the header, the index and the chunks needed. Or bytes
// already in memory (parse_rosbag), read the same way.
class BagFile {
 public:
  BagFile(std::string_view bytes, std::string name)
      : path_(std::move(name)), memory_(bytes), in_memory_(true), size_(bytes.size()) {}
  explicit BagFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError(path, "cannot open: " + std::string(std::strerror(errno)));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw IoError(path, "not a regular file (a bag is read by offset, not as a stream)");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~BagFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;
  std::uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(std::uint64_t at, const std::string& reason) const {
    throw ParseError(path_, 0, "byte " + std::to_string(at) + ": " + reason);
  }

  // n bytes at `at`; the caller has checked them against size(), so a short read means the
  // file shrank while it was read.
  std::string read(std::uint64_t at, std::uint64_t n) const {
    if (in_memory_) {
      return std::string(memory_.substr(static_cast<std::size_t>(at), static_cast<std::size_t>(n)));
    }
    std::string out(static_cast<std::size_t>(n), '\0');
    for (std::uint64_t got = 0; got < n;) {
      const ssize_t r =
          ::pread(fd_, &out[got], static_cast<std::size_t>(n - got), static_cast<off_t>(at + got));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) throw IoError(path_, "cannot read: " + std::string(std::strerror(errno)));
      if (r == 0) fail(at + got, "the file ended early (truncated while read?)");
      got += static_cast<std::uint64_t>(r);
    }
    return out;
  }

  // The bytes of the whole record at `at` (both lengths checked against the file's size).
  std::string record_bytes(std::uint64_t at) const {
    const std::uint64_t header = length_at(at, "record header");
    const std::uint64_t data = length_at(at + kLengthBytes + header, "record data");
    return read(at, 2 * kLengthBytes + header + data);
  }

 private:
  std::uint64_t length_at(std::uint64_t at, const char* what) const {
    if (at > size_ || size_ - at < kLengthBytes) {
      fail(at, std::string(what) + " length runs past the end of the file (" +
                   std::to_string(size_) + " bytes): truncated bag");
    }
    const std::uint64_t n = Cursor::le(read(at, kLengthBytes));
    if (n > size_ - at - kLengthBytes) {
      fail(at, std::string(what) + " of " + std::to_string(n) + " bytes runs past the end of " +
                   "the file (" + std::to_string(size_ - at - kLengthBytes) +
                   " bytes left): truncated bag");
    }
    return n;
  }
  std::string path_;
  std::string_view memory_;
  bool in_memory_ = false;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

struct Connection {
  std::string topic, type, md5sum;
};

struct ChunkInfo {
  std::uint64_t pos = 0;
  std::map<std::uint32_t, std::uint32_t> counts;  // messages per connection
};

struct BagIndex {
  std::map<std::uint32_t, Connection> connections;
  std::vector<ChunkInfo> chunks;
};

Origin file_origin(const BagFile& f, std::uint64_t at) { return Origin{&f.path(), at, false, 0}; }

// The version line and the bag header record: the index position and record counts.
void read_bag_header(const BagFile& f, std::uint64_t* index_pos, std::uint32_t* connections,
                     std::uint32_t* chunks) {
  const std::string magic = f.read(0, std::min<std::uint64_t>(f.size(), kMagic.size()));
  if (magic != kMagic) {
    if (magic.compare(0, kMagicPrefix.size(), kMagicPrefix) == 0) {
      throw ParseError(f.path(), 0,
                       "bag format " + quoted(magic.substr(kMagicPrefix.size())) +
                           " is not supported (only 2.0, the format of ROS 1 since C Turtle)");
    }
    throw ParseError(f.path(), 0, "not a ROS 1 bag (it does not start with \"#ROSBAG V2.0\")");
  }
  const std::string bytes = f.record_bytes(kMagic.size());
  Cursor c(bytes, file_origin(f, kMagic.size()));
  const Record r = next_record(c);
  if (r.op != kOpBagHeader) c.fail("the first record is not a bag header (op 3)", 0);
  *index_pos = int_field(r, "index_pos", 8);
  *connections = static_cast<std::uint32_t>(int_field(r, "conn_count", 4));
  *chunks = static_cast<std::uint32_t>(int_field(r, "chunk_count", 4));
  if (*index_pos == 0) {
    throw ParseError(f.path(), 0,
                     "the bag has no index (its recording did not finish); `rosbag reindex` "
                     "repairs it");
  }
  if (*index_pos < kMagic.size() + bytes.size() || *index_pos >= f.size()) {
    throw ParseError(f.path(), 0,
                     "the index position " + std::to_string(*index_pos) + " is outside the file (" +
                         std::to_string(f.size()) +
                         " bytes): truncated bag? (`rosbag reindex` may recover it)");
  }
}

Connection parse_connection(const Record& r) {
  Connection conn;
  conn.topic = std::string(text_field(r.fields, "topic", r.header));
  const Fields f = parse_fields(r.data);
  conn.type = std::string(text_field(f, "type", r.data));
  conn.md5sum = std::string(text_field(f, "md5sum", r.data));
  return conn;
}

ChunkInfo parse_chunk_info(const Record& r) {
  if (int_field(r, "ver", 4) != kChunkInfoVersion) r.header.fail("chunk info version is not 1", 0);
  ChunkInfo info;
  info.pos = int_field(r, "chunk_pos", 8);
  const std::uint64_t count = int_field(r, "count", 4);
  Cursor d = r.data;
  if (d.left() != count * 8) {
    d.fail("chunk info of " + std::to_string(count) + " connections has " +
           std::to_string(d.left()) + " bytes, not " + std::to_string(count * 8));
  }
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint32_t conn = d.u32("chunk info connection");
    info.counts[conn] += d.u32("chunk info count");
  }
  return info;
}

// The index (conn_count connection records, then chunk_count chunk infos, from index_pos on).
BagIndex read_index(const BagFile& f) {
  std::uint64_t index_pos = 0;
  std::uint32_t n_connections = 0, n_chunks = 0;
  read_bag_header(f, &index_pos, &n_connections, &n_chunks);
  const std::string bytes = f.read(index_pos, f.size() - index_pos);
  Cursor c(bytes, file_origin(f, index_pos));
  BagIndex index;
  for (std::uint64_t k = 0; k < std::uint64_t{n_connections} + n_chunks; ++k) {
    const Record r = next_record(c);
    const bool want_connection = k < n_connections;
    if (r.op != (want_connection ? kOpConnection : kOpChunkInfo)) {
      c.fail(std::string("expected a ") + (want_connection ? "connection" : "chunk info") +
                 " record of the index, found op " + std::to_string(r.op),
             r.start);
    }
    if (want_connection) {
      index.connections[static_cast<std::uint32_t>(int_field(r, "conn", 4))] = parse_connection(r);
    } else {
      index.chunks.push_back(parse_chunk_info(r));
    }
  }
  return index;
}

// Grows `out` (doubling, up to limit bytes) when it is full; false when it is at the limit.
bool grow(std::string* out, std::uint64_t limit) {
  if (out->size() >= limit) return false;
  out->resize(static_cast<std::size_t>(std::min<std::uint64_t>(limit, 2 * out->size())));
  return true;
}

std::string initial_buffer(std::uint64_t compressed, std::uint64_t limit) {
  const std::uint64_t guess = std::max(kMinDecompressBuffer, compressed * kInitialExpansion);
  return std::string(static_cast<std::size_t>(std::min(limit, guess)), '\0');
}

// bz2 data (one stream) into at most `limit` bytes; returns the bytes out, or throws.
std::string bunzip(const Cursor& data, std::string_view in, std::uint64_t limit) {
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) throw std::bad_alloc();
  std::unique_ptr<bz_stream, int (*)(bz_stream*)> guard(&s, BZ2_bzDecompressEnd);
  std::string out = initial_buffer(in.size(), limit);
  s.next_in = const_cast<char*>(in.data());  // bzlib's API is not const-correct; it only reads
  s.avail_in = static_cast<unsigned>(in.size());
  for (;;) {
    if (s.total_out_lo32 == out.size() && !grow(&out, limit)) break;
    const std::size_t done = s.total_out_lo32;  // < limit <= 2^30 + 1: the low word is all
    s.next_out = &out[done];
    s.avail_out = static_cast<unsigned>(out.size() - done);
    const int rc = BZ2_bzDecompress(&s);
    if (rc == BZ_STREAM_END) break;
    if (rc != BZ_OK)
      data.fail("bz2 chunk data is corrupt (bzlib error " + std::to_string(rc) + ")");
    if (s.avail_in == 0 && s.avail_out > 0) data.fail("bz2 chunk data ends early");
  }
  out.resize(s.total_out_lo32);
  return out;
}

// An LZ4 frame (rosbag's roslz4 writes the LZ4 frame format) into at most `limit` bytes.
std::string unlz4(const Cursor& data, std::string_view in, std::uint64_t limit) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::bad_alloc();
  std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> guard(ctx,
                                                                     LZ4F_freeDecompressionContext);
  std::string out = initial_buffer(in.size(), limit);
  std::size_t done = 0, used = 0;
  for (;;) {
    if (done == out.size() && !grow(&out, limit)) break;
    std::size_t out_n = out.size() - done, in_n = in.size() - used;
    const std::size_t hint =
        LZ4F_decompress(ctx, &out[done], &out_n, in.data() + used, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      data.fail(std::string("lz4 chunk data is corrupt (") + LZ4F_getErrorName(hint) + ")");
    }
    done += out_n;
    used += in_n;
    if (hint == 0) break;  // the frame is complete
    if (used == in.size() && out_n == 0) data.fail("lz4 chunk data ends early");
  }
  out.resize(done);
  return out;
}

// The decompressed contents of the chunk record at `pos`.
std::string read_chunk(const BagFile& f, std::uint64_t pos) {
  const std::string bytes = f.record_bytes(pos);
  Cursor c(bytes, file_origin(f, pos));
  const Record r = next_record(c);
  if (r.op != kOpChunk) c.fail("the index names a chunk here, but the record is not one", 0);
  const std::string_view compression = text_field(r.fields, "compression", r.header);
  const std::uint64_t size = int_field(r, "size", 4);
  if (size > kMaxRosbagChunkBytes) {
    r.header.fail("chunk of " + std::to_string(size) + " bytes: more than the " +
                      std::to_string(kMaxRosbagChunkBytes) + " this reader accepts",
                  0);
  }
  Cursor data = r.data;
  const std::string_view in = data.take(data.left(), "chunk data");
  std::string out;
  if (compression == "none") {
    out = std::string(in);
  } else if (compression == "bz2") {
    out = bunzip(r.data, in, size + 1);
  } else if (compression == "lz4") {
    out = unlz4(r.data, in, size + 1);
  } else {
    r.header.fail("chunk compression " + quoted(compression) + " is not none, bz2 or lz4", 0);
  }
  if (out.size() != size) {
    r.data.fail("chunk data is " + std::to_string(out.size()) + (out.size() > size ? "+" : "") +
                    " bytes (decompressed), its header says " + std::to_string(size),
                0);
  }
  return out;
}

// One stamped transform (or pose) of a message, frames without leading '/'.
struct Stamped {
  std::uint64_t secs = 0;
  std::uint32_t nsecs = 0;
  std::string parent, child;
  std::array<double, 3> t{};
  std::array<double, 4> q{};  // x y z w
};

std::string strip_slashes(std::string_view frame) {
  while (!frame.empty() && frame.front() == '/') frame.remove_prefix(1);
  return std::string(frame);
}

void read_header(Cursor& c, Stamped* s) {
  c.u32("header.seq");
  s->secs = c.u32("header.stamp.secs");
  const std::size_t at = c.pos();
  s->nsecs = c.u32("header.stamp.nsecs");
  if (s->nsecs >= kNanosecondsPerSecond) {
    c.fail("header.stamp.nsecs " + std::to_string(s->nsecs) + " is not below 1e9", at);
  }
  s->parent = strip_slashes(c.str("header.frame_id"));
}

void read_pose(Cursor& c, Stamped* s) {
  for (double& x : s->t) x = c.f64("pose");
  for (double& x : s->q) x = c.f64("pose");
}

Stamped read_transform_stamped(Cursor& c) {
  Stamped s;
  read_header(c, &s);
  s.child = strip_slashes(c.str("child_frame_id"));
  read_pose(c, &s);
  return s;
}

// The stamped poses of one message of `kind` (several for a tf message).
std::vector<Stamped> decode(Cursor c, const MsgType& type) {
  std::vector<Stamped> out;
  if (type.kind == MsgKind::kTf) {
    const std::uint32_t n = c.u32("transforms length");
    if (n > c.left() / kMinTransformBytes) {
      c.fail(std::to_string(n) + " transforms cannot fit in the " + std::to_string(c.left()) +
             " bytes left of the message");
    }
    for (std::uint32_t k = 0; k < n; ++k) out.push_back(read_transform_stamped(c));
  } else if (type.kind == MsgKind::kTransformStamped) {
    out.push_back(read_transform_stamped(c));
  } else {
    Stamped s;
    read_header(c, &s);
    if (type.kind == MsgKind::kOdometry) s.child = strip_slashes(c.str("child_frame_id"));
    read_pose(c, &s);
    if (type.kind != MsgKind::kPoseStamped) c.take(kCovarianceBytes, "pose.covariance");
    if (type.kind == MsgKind::kOdometry) c.take(kTwistBytes + kCovarianceBytes, "twist");
    out.push_back(std::move(s));
  }
  if (c.left() != 0) {
    c.fail(std::to_string(c.left()) + " bytes after the end of a " + type.name +
           " message (another type?)");
  }
  return out;
}

// One decoded message of a wanted connection, with what orders it: its receive time, then its
// place in the file (rosbag reads a topic in receive-time order).
struct Message {
  std::uint64_t time = 0;  // receive time, secs << 32 | nsecs
  std::uint64_t chunk = 0;
  std::uint64_t offset = 0;
  std::uint32_t conn = 0;
  std::vector<Stamped> poses;
};

const MsgType* find_type(const std::string& name, std::size_t first, std::size_t end) {
  for (std::size_t k = first; k < end; ++k) {
    if (name == kTypes[k].name) return &kTypes[k];
  }
  return nullptr;
}

// Every message of the connections in `wanted` (with their types), in receive-time order.
std::vector<Message> read_messages(const BagFile& f, const BagIndex& index,
                                   const std::map<std::uint32_t, const MsgType*>& wanted) {
  std::vector<Message> out;
  for (const ChunkInfo& info : index.chunks) {
    bool needed = false;
    for (const auto& [conn, count] : info.counts) needed |= count > 0 && wanted.count(conn) > 0;
    if (!needed) continue;
    const std::string chunk = read_chunk(f, info.pos);
    Cursor c(chunk, Origin{&f.path(), 0, true, info.pos});
    while (c.left() > 0) {
      const Record r = next_record(c);
      if (r.op != kOpMessageData) continue;
      const auto conn = static_cast<std::uint32_t>(int_field(r, "conn", 4));
      const auto it = wanted.find(conn);
      if (it == wanted.end()) continue;
      const std::uint64_t time = int_field(r, "time", 8);  // secs, then nsecs (little endian)
      out.push_back(Message{(time & 0xffffffffu) << 32 | time >> 32, info.pos, r.start, conn,
                            decode(r.data, *it->second)});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Message& a, const Message& b) {
    return std::tie(a.time, a.chunk, a.offset) < std::tie(b.time, b.chunk, b.offset);
  });
  return out;
}

std::string where(const Message& m) {
  return "the message at byte " + std::to_string(m.offset) + " of the decompressed chunk at byte " +
         std::to_string(m.chunk);
}

// A rigid transform as rosbag_to_tum.py composes them: translation and quaternion x y z w, the
// same products in the same order.
struct Rigid {
  std::array<double, 3> t{0, 0, 0};
  std::array<double, 4> q{0, 0, 0, 1};
};

std::array<double, 4> qmul(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const auto [ax, ay, az, aw] = a;
  const auto [bx, by, bz, bw] = b;
  return {aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz};
}

std::array<double, 3> rotate(const std::array<double, 4>& q, const std::array<double, 3>& v) {
  const std::array<double, 4> r =
      qmul(qmul(q, {v[0], v[1], v[2], 0.0}), {-q[0], -q[1], -q[2], q[3]});
  return {r[0], r[1], r[2]};
}

Rigid compose(const Rigid& a, const Rigid& b) {
  const std::array<double, 3> t = rotate(a.q, b.t);
  return {{a.t[0] + t[0], a.t[1] + t[1], a.t[2] + t[2]}, qmul(a.q, b.q)};
}

Rigid invert(const Rigid& a) {
  const std::array<double, 4> qi = {-a.q[0], -a.q[1], -a.q[2], a.q[3]};
  const std::array<double, 3> t = rotate(qi, a.t);
  return {{-t[0], -t[1], -t[2]}, qi};
}

// One output row before the pose reader sees it.
struct Row {
  std::uint64_t secs;
  std::uint32_t nsecs;
  Rigid pose;
  const Message* from;
};

std::string row_text(const Row& r) {
  char buf[256];
  const int n =
      std::snprintf(buf, sizeof buf, "%llu.%09u %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                    static_cast<unsigned long long>(r.secs), r.nsecs, r.pose.t[0], r.pose.t[1],
                    r.pose.t[2], r.pose.q[0], r.pose.q[1], r.pose.q[2], r.pose.q[3]);
  return std::string(buf, static_cast<std::size_t>(std::max(n, 0)));
}

// The rows through the pose reader (TUM rows, seconds), its errors naming the message.
PoseLog to_log(const std::vector<Row>& rows, const std::string& path, const std::string& source,
               const ReadOptions& options) {
  std::string tum;
  for (const Row& r : rows) tum += row_text(r);
  const ReadOptions opt = detail::derived_tum_options(options);
  try {
    return parse_pose_text(tum, path, opt);
  } catch (const ParseError& e) {
    if (e.line() > 0 && e.line() <= static_cast<int>(rows.size())) {
      const Row& r = rows[static_cast<std::size_t>(e.line() - 1)];
      throw ParseError(path, 0,
                       where(*r.from) + " (pose " + std::to_string(e.line()) + " of " + source +
                           "): " + e.reason());
    }
    throw ParseError(path, 0, source + ": " + e.reason());
  }
}

Rigid rigid(const Stamped& s) { return Rigid{s.t, s.q}; }

// The type of connection `conn` if it is one of kTypes[first, end) with the type's md5sum.
const MsgType* checked_type(const std::string& path, std::uint32_t id, const Connection& conn,
                            std::size_t first, std::size_t end) {
  const MsgType* type = find_type(conn.type, first, end);
  if (type == nullptr) return nullptr;
  if (conn.md5sum != type->md5sum) {
    throw ParseError(path, 0,
                     "connection " + std::to_string(id) + " (" + conn.topic + ", " + conn.type +
                         ") has md5sum " + quoted(conn.md5sum) + ", not " + type->md5sum +
                         ": another definition of the type");
  }
  return type;
}

// topic -> type; a topic recorded with two types is refused.
std::map<std::string, std::string> topic_types(const BagIndex& index, const std::string& path) {
  std::map<std::string, std::string> types;
  for (const auto& [id, conn] : index.connections) {
    const auto [it, added] = types.emplace(conn.topic, conn.type);
    if (!added && it->second != conn.type) {
      throw ParseError(path, 0,
                       "topic " + conn.topic + " has messages of two types, " + it->second +
                           " and " + conn.type);
    }
  }
  return types;
}

std::string list_topics(const std::map<std::string, std::string>& types) {
  std::string out;
  for (const auto& [topic, type] : types)
    out += (out.empty() ? "" : ", ") + topic + " (" + type + ")";
  return out.empty() ? "none" : out;
}

PoseLog read_topic(const BagFile& f, const BagIndex& index, const std::string& topic,
                   const std::string& type, const ReadOptions& options) {
  std::map<std::uint32_t, const MsgType*> wanted;
  for (const auto& [id, conn] : index.connections) {
    if (conn.topic != topic) continue;
    const MsgType* t = checked_type(f.path(), id, conn, 0, kPoseTypeCount);
    if (t == nullptr) {
      std::string names;
      for (std::size_t k = 0; k < kPoseTypeCount; ++k)
        names += (k ? ", " : "") + std::string(kTypes[k].name);
      throw ParseError(f.path(), 0, topic + " is " + type + ", not one of " + names);
    }
    wanted[id] = t;
  }
  const std::vector<Message> messages = read_messages(f, index, wanted);
  if (messages.empty()) throw ParseError(f.path(), 0, topic + " has no messages");
  std::vector<Row> rows;
  rows.reserve(messages.size());
  for (const Message& m : messages) {
    const Stamped& s = m.poses.front();
    rows.push_back(Row{s.secs, s.nsecs, rigid(s), &m});
  }
  return to_log(rows, f.path(), topic, options);
}

// The tf tree: each edge (parent, child) with its transforms in read order.
struct Edge {
  std::string parent, child;
  bool is_static = false;  // one of its transforms came on tf_static
  std::vector<std::pair<const Message*, const Stamped*>> values;
};

std::vector<Edge> tf_edges(const std::vector<Message>& messages, const BagIndex& index) {
  std::vector<Edge> edges;  // in order of first appearance, as the script's dict
  std::map<std::pair<std::string, std::string>, std::size_t> at;
  for (const Message& m : messages) {
    const bool is_static = strip_slashes(index.connections.at(m.conn).topic) == "tf_static";
    for (const Stamped& s : m.poses) {
      const auto [it, added] = at.emplace(std::make_pair(s.parent, s.child), edges.size());
      if (added) edges.push_back(Edge{s.parent, s.child, false, {}});
      Edge& e = edges[it->second];
      e.values.emplace_back(&m, &s);
      e.is_static |= is_static;
    }
  }
  return edges;
}

bool constant(const Edge& e) {
  if (e.is_static) return true;
  const Stamped& first = *e.values.front().second;
  return std::all_of(e.values.begin(), e.values.end(), [&](const auto& v) {
    return v.second->t == first.t && v.second->q == first.q;
  });
}

std::string edge_name(const Edge& e) { return e.parent + ":" + e.child; }

// The path parent -> child as (edge, inverted) steps: the first a breadth-first search finds,
// neighbours in the edges' order. false (and *path untouched) when the frames are not connected.
using Path = std::vector<std::pair<std::size_t, bool>>;
bool find_chain(const std::vector<Edge>& edges, const std::string& parent, const std::string& child,
                Path* path) {
  std::map<std::string, std::vector<std::tuple<std::string, std::size_t, bool>>> next;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    next[edges[i].parent].emplace_back(edges[i].child, i, false);
    next[edges[i].child].emplace_back(edges[i].parent, i, true);
  }
  std::map<std::string, Path> seen = {{parent, {}}};
  for (std::vector<std::string> frontier = {parent}; !frontier.empty();) {
    std::vector<std::string> later;
    for (const std::string& frame : frontier) {
      for (const auto& [other, edge, inverted] : next[frame]) {
        if (seen.count(other) > 0) continue;
        Path p = seen[frame];
        p.emplace_back(edge, inverted);
        seen.emplace(other, std::move(p));
        later.push_back(other);
      }
    }
    frontier.swap(later);
  }
  const auto it = seen.find(child);
  if (it == seen.end()) return false;
  *path = it->second;
  return true;
}

// A stamp in nanoseconds: exact, for ordering, matching and the interpolation fraction.
std::int64_t nanoseconds(const Stamped& s) {
  return static_cast<std::int64_t>(s.secs) * kNanosecondsPerSecond + s.nsecs;
}

// The gap rule as the messages state it, from the constants.
std::string gap_rule() {
  char buf[64];
  std::snprintf(buf, sizeof buf, "max(%g s, %lld median intervals)", kMinInterpolationGapNs / 1e9,
                static_cast<long long>(kInterpolationGapIntervals));
  return buf;
}

std::string stamp_text(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(ns / kNanosecondsPerSecond),
                static_cast<long long>(ns % kNanosecondsPerSecond));
  return buf;
}

// A moving edge's transforms by stamp, one per stamp (the first read of a repeated stamp, as
// tf2's cache keeps it), and the longest span between two neighbours it interpolates across.
struct Timeline {
  std::vector<std::int64_t> stamps;
  std::vector<Rigid> values;
  std::int64_t max_gap = 0;
};

Timeline timeline(const Edge& e) {
  std::vector<std::pair<std::int64_t, Rigid>> v;
  v.reserve(e.values.size());
  for (const auto& [message, stamped] : e.values)
    v.emplace_back(nanoseconds(*stamped), rigid(*stamped));
  std::stable_sort(v.begin(), v.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Timeline tl;
  for (const auto& [t, T] : v) {
    if (!tl.stamps.empty() && tl.stamps.back() == t) continue;
    tl.stamps.push_back(t);
    tl.values.push_back(T);
  }
  std::vector<std::int64_t> steps;
  for (std::size_t k = 1; k < tl.stamps.size(); ++k)
    steps.push_back(tl.stamps[k] - tl.stamps[k - 1]);
  std::int64_t median = 0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    median = steps[steps.size() / 2];
  }
  // Saturated: stamps span up to 2^32 s, ten times which does not fit in int64 nanoseconds.
  const std::int64_t most = std::numeric_limits<std::int64_t>::max();
  tl.max_gap = std::max(kMinInterpolationGapNs, median > most / kInterpolationGapIntervals
                                                    ? most
                                                    : kInterpolationGapIntervals * median);
  return tl;
}

// Rotation by slerp on the shortest arc, translation linearly: tf2's TimeCache::interpolate.
// The angle comes from atan2 of |a - b| and |a + b|, accurate for the tiny angles between
// neighbouring transforms where acos of the dot product loses half its digits.
Rigid interpolate(const Rigid& a, const Rigid& b, double r) {
  std::array<double, 4> qb = b.q;
  double dot = 0;
  for (int i = 0; i < 4; ++i) dot += a.q[i] * qb[i];
  if (dot < 0) {
    for (double& x : qb) x = -x;
  }
  double minus = 0, plus = 0;
  for (int i = 0; i < 4; ++i) {
    minus += (a.q[i] - qb[i]) * (a.q[i] - qb[i]);
    plus += (a.q[i] + qb[i]) * (a.q[i] + qb[i]);
  }
  const double angle = 2 * std::atan2(std::sqrt(minus), std::sqrt(plus));
  Rigid out;
  for (int i = 0; i < 3; ++i) out.t[i] = (1 - r) * a.t[i] + r * b.t[i];
  if (angle == 0) {
    out.q = a.q;
    return out;
  }
  const double s = std::sin(angle);
  const double wa = std::sin((1 - r) * angle) / s, wb = std::sin(r * angle) / s;
  for (int i = 0; i < 4; ++i) out.q[i] = wa * a.q[i] + wb * qb[i];
  return out;
}

enum class Lookup { kFound, kOutside, kGap };

// The edge's transform at `t`: exactly its own at a matching stamp, else interpolated between
// its neighbours; never extrapolated, nor across a gap longer than tl.max_gap.
Lookup look_up(const Timeline& tl, std::int64_t t, Rigid* out) {
  const auto it = std::lower_bound(tl.stamps.begin(), tl.stamps.end(), t);
  if (it == tl.stamps.end()) return Lookup::kOutside;
  const auto k = static_cast<std::size_t>(it - tl.stamps.begin());
  if (*it == t) {
    *out = tl.values[k];
    return Lookup::kFound;
  }
  if (k == 0) return Lookup::kOutside;
  const std::int64_t t0 = tl.stamps[k - 1], t1 = tl.stamps[k];
  if (t1 - t0 > tl.max_gap) return Lookup::kGap;
  *out = interpolate(tl.values[k - 1], tl.values[k], double(t - t0) / double(t1 - t0));
  return Lookup::kFound;
}

// The rows of a chain and what was dropped: rows[i] is transform clock_index[i] of the clock.
struct ChainRows {
  std::vector<Row> rows;
  std::vector<std::size_t> clock_index;
  std::size_t clock = 0;  // the edge whose stamps the rows have
  std::vector<std::size_t> moving;
  std::size_t outside = 0, gaps = 0;  // rows dropped: out of another edge's range, in a gap
  std::set<std::size_t> outside_edges, gap_edges;
};

// The edge giving the output stamps: the moving edge with the fewest transforms (every row then
// has a transform of its own on the sparsest edge, the others interpolated between denser
// neighbours), ties to the one nearest PARENT; the first edge when none moves.
std::size_t clock_edge(const std::vector<Edge>& edges, const Path& path,
                       const std::vector<std::size_t>& moving) {
  if (moving.empty()) return path.front().first;
  std::size_t best = moving.front();
  for (std::size_t e : moving) {
    if (edges[e].values.size() < edges[best].values.size()) best = e;
  }
  return best;
}

// T_parent_child along `path` at each stamp of the clock edge (once, at the first edge's last
// stamp, when no edge moves): constant edges give their last transform, the clock its own, the
// other moving edges theirs at the clock's stamp (look_up).
ChainRows chain_rows(const std::vector<Edge>& edges, const Path& path) {
  ChainRows c;
  std::map<std::size_t, Timeline> timelines;
  for (const auto& [edge, inverted] : path) {
    if (!constant(edges[edge])) c.moving.push_back(edge);
  }
  c.clock = clock_edge(edges, path, c.moving);
  for (std::size_t e : c.moving) {
    if (e != c.clock) timelines.emplace(e, timeline(edges[e]));
  }
  const Edge& clock = edges[c.clock];
  const std::size_t n = c.moving.empty() ? 1 : clock.values.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t index = c.moving.empty() ? clock.values.size() - 1 : k;
    const auto& [message, stamped] = clock.values[index];
    const std::int64_t t = nanoseconds(*stamped);
    Rigid T;
    Lookup found = Lookup::kFound;
    for (const auto& [edge, inverted] : path) {
      const Edge& e = edges[edge];
      Rigid tr = rigid(*e.values.back().second);
      if (edge == c.clock) tr = rigid(*stamped);
      const auto tl = timelines.find(edge);
      if (tl != timelines.end()) {
        const Lookup l = look_up(tl->second, t, &tr);
        if (l == Lookup::kOutside) c.outside_edges.insert(edge);
        if (l == Lookup::kGap) c.gap_edges.insert(edge);
        if (l != Lookup::kFound && found == Lookup::kFound) found = l;
      }
      T = compose(T, inverted ? invert(tr) : tr);
    }
    if (found == Lookup::kOutside) ++c.outside;
    if (found == Lookup::kGap) ++c.gaps;
    if (found != Lookup::kFound) continue;
    c.rows.push_back(Row{stamped->secs, stamped->nsecs, T, message});
    c.clock_index.push_back(index);
  }
  return c;
}

std::string edge_list(const std::vector<Edge>& edges, const std::set<std::size_t>& which) {
  std::string out;
  for (std::size_t e : which) out += (out.empty() ? "" : ", ") + edge_name(edges[e]);
  return out;
}

// Each moving edge with its stamp range, for the refusal of a chain whose rows all dropped.
std::string ranges(const std::vector<Edge>& edges, const ChainRows& c) {
  std::string out;
  for (std::size_t e : c.moving) {
    const Timeline tl = timeline(edges[e]);
    out += (out.empty() ? "" : ", ") + edge_name(edges[e]) + " " + stamp_text(tl.stamps.front()) +
           " to " + stamp_text(tl.stamps.back()) + " s" + (e == c.clock ? " (the clock)" : "");
  }
  return out;
}

// The warnings for the rows chain_rows dropped, one line per reason with its count.
void warn_dropped(const std::vector<Edge>& edges, const ChainRows& c, const std::string& path,
                  std::vector<std::string>* warnings) {
  const std::string of = " of the " + std::to_string(c.rows.size() + c.outside + c.gaps) +
                         " stamps of " + edge_name(edges[c.clock]) + " (the chain's clock)";
  if (c.outside > 0) {
    warnings->push_back(path + ": " + std::to_string(c.outside) + of +
                        " lie outside the time range of moving edge(s) " +
                        edge_list(edges, c.outside_edges) +
                        " and were dropped (tf does not extrapolate)");
  }
  if (c.gaps > 0) {
    warnings->push_back(path + ": " + std::to_string(c.gaps) + of + " fall between transforms of " +
                        edge_list(edges, c.gap_edges) + " more than " + gap_rule() +
                        " apart and were dropped "
                        "(interpolating across the gap would invent motion)");
  }
}

PoseLog read_frames(const BagFile& f, const BagIndex& index, std::string parent, std::string child,
                    const std::string& source, const ReadOptions& options) {
  parent = strip_slashes(parent);
  child = strip_slashes(child);
  if (parent.empty() || child.empty()) {
    throw ParseError(f.path(), 0, quoted(source) + ": PARENT:CHILD needs two frame names");
  }
  if (parent == child) throw ParseError(f.path(), 0, source + ": PARENT and CHILD are one frame");
  std::map<std::uint32_t, const MsgType*> wanted;
  for (const auto& [id, conn] : index.connections) {
    if (std::find(std::begin(kTfTopics), std::end(kTfTopics), conn.topic) == std::end(kTfTopics)) {
      continue;
    }
    const MsgType* t = checked_type(f.path(), id, conn, kPoseTypeCount, kTypes.size());
    if (t == nullptr) {
      throw ParseError(f.path(), 0, conn.topic + " is " + conn.type + ", not tf2_msgs/TFMessage");
    }
    wanted[id] = t;
  }
  const std::vector<Message> messages = read_messages(f, index, wanted);
  const std::vector<Edge> edges = tf_edges(messages, index);
  Path path;
  if (!find_chain(edges, parent, child, &path)) {
    std::vector<std::string> names;
    for (const Edge& e : edges) names.push_back(edge_name(e));
    std::sort(names.begin(), names.end());
    std::string list;
    for (const std::string& s : names) list += (list.empty() ? "" : ", ") + s;
    throw ParseError(
        f.path(), 0,
        "no tf chain from " + parent + " to " + child + " in the bag (its tf edges: " +
            (list.empty() ? std::string("none, no /tf or /tf_static messages") : list) + ")");
  }
  const ChainRows c = chain_rows(edges, path);
  if (c.rows.empty()) {
    throw ParseError(f.path(), 0,
                     "the chain " + source +
                         " has no stamp of its clock inside the time ranges of "
                         "its other moving edges, with no gap over " +
                         gap_rule() + " (tf does not extrapolate): " + ranges(edges, c));
  }
  PoseLog log = to_log(c.rows, f.path(), source, options);
  for (int& line : log.lines) line = static_cast<int>(c.clock_index[line - 1]) + 1;
  std::vector<std::string> warnings;
  warn_dropped(edges, c, f.path(), &warnings);
  log.warnings.insert(log.warnings.begin(), warnings.begin(), warnings.end());
  return log;
}

}  // namespace

std::vector<RosbagTopic> list_rosbag_topics(const std::string& path) {
  const BagFile f(path);
  const BagIndex index = read_index(f);
  std::map<std::string, RosbagTopic> topics;
  for (const auto& [id, conn] : index.connections) {
    RosbagTopic& t = topics[conn.topic];
    t.name = conn.topic;
    t.type = conn.type;
    for (const ChunkInfo& c : index.chunks) {
      const auto it = c.counts.find(id);
      if (it != c.counts.end()) t.messages += it->second;
    }
  }
  std::vector<RosbagTopic> out;
  for (auto& [name, t] : topics) out.push_back(std::move(t));
  return out;
}

namespace {

PoseLog read_source(const BagFile& f, const std::string& source, const ReadOptions& options) {
  const std::string& path = f.path();
  const BagIndex index = read_index(f);
  const std::map<std::string, std::string> types = topic_types(index, path);
  const auto topic = types.find(source);
  if (topic != types.end()) return read_topic(f, index, source, topic->second, options);
  const std::size_t colon = source.find(':');
  if (colon != std::string::npos && source.front() != '/') {
    return read_frames(f, index, source.substr(0, colon), source.substr(colon + 1), source,
                       options);
  }
  throw ParseError(path, 0,
                   quoted(source) + " is not a topic of the bag (topics: " + list_topics(types) +
                       ") nor a PARENT:CHILD frame pair");
}

}  // namespace

PoseLog read_rosbag_poses(const std::string& path, const std::string& source,
                          const ReadOptions& options) {
  return read_source(BagFile(path), source, options);
}

PoseLog parse_rosbag(std::string_view bytes, const std::string& name, const std::string& source,
                     const ReadOptions& options) {
  return read_source(BagFile(bytes, name), source, options);
}

}  // namespace axxb::io
