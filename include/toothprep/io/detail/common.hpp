#pragma once
/// \file
/// Private helpers shared by the mesh readers and writers: whole-file reading and writing, error
/// messages that name the file and the place, number parsing with std::from_chars, byte order.

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "toothprep/core/error.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep::io_detail {

/// Throws IoError("<name>: <where>: <what>").
[[noreturn]] inline void fail(std::string_view name, std::string_view where, std::string_view what) {
  std::string msg;
  msg.reserve(name.size() + where.size() + what.size() + 4);
  msg.append(name).append(": ");
  if (!where.empty()) msg.append(where).append(": ");
  msg.append(what);
  throw IoError(msg);
}
inline std::string at_byte(std::uint64_t offset) { return "byte " + std::to_string(offset); }
inline std::string at_line(std::uint64_t line) { return "line " + std::to_string(line); }
[[noreturn]] inline void fail_byte(std::string_view name, std::uint64_t offset, std::string_view what) {
  fail(name, at_byte(offset), what);
}
[[noreturn]] inline void fail_line(std::string_view name, std::uint64_t line, std::string_view what) {
  fail(name, at_line(line), what);
}

/// Quotes a token for a message, cut to 32 characters and with control bytes escaped.
inline std::string quote(std::string_view token) {
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(token.size(), 32);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7f) {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (token.size() > n) out += "...";
  return out + "'";
}

/// A whole file's bytes (not zero-initialised before reading: a 50 MB STL is read once, not
/// written twice).
class FileBytes {
 public:
  std::string_view view() const { return {data_.get(), size_}; }
  std::size_t size() const { return size_; }

  void reserve_exact(std::size_t n) {
    if (n <= capacity_) return;
    std::unique_ptr<char[]> bigger(new char[n]);
    if (size_) std::memcpy(bigger.get(), data_.get(), size_);
    data_ = std::move(bigger);
    capacity_ = n;
  }
  char* end() { return data_.get() + size_; }
  std::size_t room() const { return capacity_ - size_; }
  void grow(std::size_t n) { size_ += n; }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

/// Reads a whole file into memory. Throws IoError naming the file when it cannot be opened or read.
inline FileBytes read_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(name, "", "is a directory, not a mesh file");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) fail(name, "", std::string("cannot open for reading (") + std::strerror(errno) + ")");
  FileBytes data;
  const auto size = std::filesystem::file_size(path, ec);
  data.reserve_exact(ec ? std::size_t(1) << 16 : static_cast<std::size_t>(size) + 1);
  // Read until the end: the file may have grown, or file_size may not apply (a pipe).
  for (;;) {
    if (data.room() == 0) data.reserve_exact(2 * data.size() + (std::size_t(1) << 16));
    const std::size_t n = std::fread(data.end(), 1, data.room(), f.get());
    if (n == 0) break;
    data.grow(n);
  }
  if (std::ferror(f.get())) fail(name, "", "read error (" + std::string(std::strerror(errno)) + ")");
  return data;
}

/// Writes `data` as the whole content of `path` (replacing it). Throws IoError on failure.
inline void write_file(const std::filesystem::path& path, std::string_view data) {
  const std::string name = path.string();
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!f) fail(name, "", std::string("cannot open for writing (") + std::strerror(errno) + ")");
  if (!data.empty() && std::fwrite(data.data(), 1, data.size(), f.get()) != data.size())
    fail(name, "", std::string("write error (") + std::strerror(errno) + ")");
  std::FILE* raw = f.release();
  if (std::fclose(raw) != 0) fail(name, "", std::string("write error on close (") + std::strerror(errno) + ")");
}

// ---- numbers ------------------------------------------------------------------------------------

enum class NumberStatus { ok, bad };

/// Parses a whole token as a double: decimal or scientific, optional leading '+', "nan"/"inf"
/// accepted here (callers reject non-finite coordinates with a message naming the vertex).
/// Overflow gives ±inf, underflow a denormal or zero, as strtod does.
inline NumberStatus parse_double(std::string_view token, double& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return NumberStatus::bad;
  }
  if (b == e) return NumberStatus::bad;
  const auto r = std::from_chars(b, e, out, std::chars_format::general);
  if (r.ptr != e) return NumberStatus::bad;
  if (r.ec == std::errc()) return NumberStatus::ok;
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves `out` untouched on range errors; strtod gives the saturated value.
    const std::string copy(b, e);
    out = std::strtod(copy.c_str(), nullptr);
    return NumberStatus::ok;
  }
  return NumberStatus::bad;
}

/// Parses a whole token as a signed 64-bit integer (optional leading '+').
inline NumberStatus parse_int(std::string_view token, std::int64_t& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return NumberStatus::bad;
  }
  if (b == e) return NumberStatus::bad;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e ? NumberStatus::ok : NumberStatus::bad;
}

/// "nan", "inf" or "-inf" for a non-finite value, for messages.
inline std::string non_finite_name(double x) {
  if (std::isnan(x)) return "nan";
  return x > 0 ? "inf" : "-inf";
}

/// Appends the shortest decimal text that reads back as exactly `x`.
template <class T>
void append_number(std::string& out, T x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}
inline void append_number(std::string& out, long long x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

// ---- text ---------------------------------------------------------------------------------------

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// ASCII case-insensitive equality.
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

/// Splits a line into whitespace-separated tokens, one at a time.
struct Tokens {
  std::string_view rest;
  /// The next token, or an empty view at the end of the line.
  std::string_view next() {
    std::size_t i = 0;
    while (i < rest.size() && is_space(rest[i])) ++i;
    std::size_t j = i;
    while (j < rest.size() && !is_space(rest[j])) ++j;
    const std::string_view t = rest.substr(i, j - i);
    rest.remove_prefix(j);
    return t;
  }
  bool at_end() {
    std::size_t i = 0;
    while (i < rest.size() && is_space(rest[i])) ++i;
    rest.remove_prefix(i);
    return rest.empty();
  }
};

/// Walks a text buffer line by line (1-based line numbers; '\n' ends a line, a trailing '\r' is
/// whitespace). Never reads past the buffer.
struct LineCursor {
  std::string_view data;
  std::size_t pos = 0;
  std::uint64_t line = 0;  ///< number of the line last returned

  bool next(std::string_view& out) {
    if (pos >= data.size()) return false;
    const std::size_t nl = data.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? data.size() : nl;
    out = data.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? data.size() : nl + 1;
    ++line;
    return true;
  }
};

/// Walks a text buffer token by token across lines, tracking the line of the last token.
struct TokenCursor {
  std::string_view data;
  std::size_t pos = 0;
  std::uint64_t line = 1;  ///< line of the last token returned (or of the end of the data)

  /// The next token, or an empty view at the end of the data.
  std::string_view next() {
    while (pos < data.size()) {
      const char c = data[pos];
      if (c == '\n') ++line;
      else if (!is_space(c)) break;
      ++pos;
    }
    const std::size_t b = pos;
    while (pos < data.size() && data[pos] != '\n' && !is_space(data[pos])) ++pos;
    return data.substr(b, pos - b);
  }
  /// Skips the rest of the current line (its '\n' included).
  void skip_line() {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string_view::npos) {
      pos = data.size();
    } else {
      pos = nl + 1;
      ++line;
    }
  }
};

/// True when the first bytes look like text (no control bytes other than whitespace).
inline bool looks_textual(std::string_view data, std::size_t probe = 1024) {
  const std::size_t n = std::min(data.size(), probe);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v') return false;
    if (c == 0x7f) return false;
  }
  return true;
}

// ---- bytes --------------------------------------------------------------------------------------

/// Loads a T stored at p in the given byte order (p needs sizeof(T) readable bytes).
template <class T>
T load(const char* p, bool big_endian) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

/// Appends a T to `out` in the given byte order.
template <class T>
void store(std::string& out, T v, bool big_endian) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
  out.append(b.data(), sizeof(T));
}

/// Checks a mesh about to be written: finite coordinates (within float range when the format
/// stores float32) and face indices in range. Throws InputError naming the file and the element.
template <TriangleMesh M>
void check_mesh_for_writing(const M& mesh, std::string_view name, bool float_target) {
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  for (std::size_t i = 0; i < nv; ++i) {
    const auto p = vertex(mesh, i);
    for (int k = 0; k < 3; ++k) {
      const double x = static_cast<double>(p(k));
      if (!std::isfinite(x) || (float_target && std::abs(x) > double(std::numeric_limits<float>::max())))
        throw InputError(std::string(name) + ": cannot write vertex " + std::to_string(i) + ": coordinate " +
                         std::to_string(x) + (std::isfinite(x) ? " does not fit a float" : " is not finite"));
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(mesh, f);
    for (int v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw InputError(std::string(name) + ": cannot write face " + std::to_string(f) + ": vertex index " +
                         std::to_string(v) + " out of range (the mesh has " + std::to_string(nv) + " vertices)");
  }
}

}  // namespace toothprep::io_detail
