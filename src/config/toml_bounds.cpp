#include "deltasim/config/toml_bounds.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace deltasim {

namespace {

/// A single pass over TOML text that knows just enough of the grammar to tell keys, values,
/// strings and comments apart, and counts how deep each key and bracket sits.
class NestingScanner {
 public:
  NestingScanner(std::string_view text, int outer_depth) : t_(text), outer_(outer_depth) {}

  std::optional<NestingProblem> run() {
    struct Open {
      char close;  // ']' for an array, '}' for an inline table
      int level;   // depth outside the bracket
    };
    std::vector<Open> open;
    int header_depth = outer_;  // depth of the last [table] header
    int level = outer_;         // depth at the current position
    bool key_position = true, line_start = true;
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == '\n') {
        ++line_, ++i_;
        if (open.empty()) key_position = true, line_start = true, level = header_depth;
        continue;
      }
      if (c == ' ' || c == '\t' || c == '\r') {
        ++i_;
        continue;
      }
      if (c == '#') {
        while (i_ < t_.size() && t_[i_] != '\n') ++i_;
        continue;
      }
      if (key_position) {
        const bool header = open.empty() && line_start && c == '[';
        line_start = false;
        key_position = false;
        if (header) {  // [a.b.c] or [[a.b.c]]
          ++i_;
          if (i_ < t_.size() && t_[i_] == '[') ++i_;
          header_depth = level = outer_ + key_parts();
          if (level > kMaxTomlDepth) return problem();
          continue;
        }
        // key = value: the key's parts sit below the current table. No key (`{}`, garbage):
        // the character is handled as part of a value below.
        if (const int parts = key_parts(); parts > 0) {
          level += parts;
          if (level > kMaxTomlDepth) return problem();
          skip_blanks();
          if (i_ < t_.size() && t_[i_] == '=') ++i_;
          continue;
        }
        if (i_ >= t_.size()) break;
      }
      line_start = false;
      switch (t_[i_]) {
        case '"':
        case '\'':
          skip_string();
          break;
        case '[':
        case '{':
          open.push_back({t_[i_] == '[' ? ']' : '}', level});
          key_position = t_[i_] == '{';
          ++level, ++i_;
          if (level > kMaxTomlDepth) return problem();
          break;
        case ']':
        case '}':
          if (!open.empty()) level = open.back().level, open.pop_back();
          ++i_;
          break;
        case ',':
          // In an inline table a comma starts the next key, one level inside the table.
          if (!open.empty() && open.back().close == '}') key_position = true, level = open.back().level + 1;
          ++i_;
          break;
        default:
          ++i_;
      }
    }
    return std::nullopt;
  }

 private:
  std::optional<NestingProblem> problem() const {
    return NestingProblem{line_, fmt::format("nested deeper than {} levels (dotted keys, [table] headers, arrays and "
                                             "inline tables count together)",
                                             kMaxTomlDepth)};
  }

  void skip_blanks() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t')) ++i_;
  }

  static bool bare_key_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  }

  /// Reads a dotted key (bare or quoted parts, blanks around the dots) and returns its parts.
  int key_parts() {
    int parts = 0;
    for (;;) {
      skip_blanks();
      if (i_ >= t_.size()) break;
      if (t_[i_] == '"' || t_[i_] == '\'') {
        skip_string();
      } else if (bare_key_char(t_[i_])) {
        while (i_ < t_.size() && bare_key_char(t_[i_])) ++i_;
      } else {
        break;
      }
      ++parts;
      skip_blanks();
      if (i_ >= t_.size() || t_[i_] != '.') break;
      ++i_;
    }
    return parts;
  }

  /// Skips a basic "..." or literal '...' string, single- or multi-line. Only basic strings have
  /// escapes; a multi-line string may end in up to two extra quotes ("""a""""" is `a""`).
  void skip_string() {
    const char q = t_[i_];
    const bool basic = q == '"';
    const bool multi = t_.substr(i_, 3) == std::string_view(q == '"' ? "\"\"\"" : "'''");
    i_ += multi ? 3 : 1;
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (basic && c == '\\') {
        ++i_;
        if (i_ < t_.size() && t_[i_] != '\n') ++i_;  // a line-ending backslash: count the newline below
      } else if (c == '\n') {
        if (!multi) return;  // unterminated: the parser reports it
        ++line_, ++i_;
      } else if (c == q && !multi) {
        ++i_;
        return;
      } else if (c == q) {
        std::size_t run = 0;
        while (i_ < t_.size() && t_[i_] == q) ++run, ++i_;
        if (run >= 3) return;
      } else {
        ++i_;
      }
    }
  }

  std::string_view t_;
  int outer_;
  std::size_t i_ = 0;
  std::size_t line_ = 1;
};

const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::optional<NestingProblem> find_deep_nesting(std::string_view text, int outer_depth) {
  return NestingScanner(text, outer_depth).run();
}

std::string read_toml_file(const std::filesystem::path& file, std::string_view what) {
  const std::string name = file.string();
  // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it.
  const Fd in{::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (in.fd < 0) throw TomlInputError(fmt::format("{}: cannot read the {} ({})", name, what, std::strerror(errno)));
  struct stat st {};
  if (::fstat(in.fd, &st) != 0)
    throw TomlInputError(fmt::format("{}: cannot read the {} ({})", name, what, std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    throw TomlInputError(fmt::format("{}: the {} is {}; it must be a regular file", name, what, file_kind(st.st_mode)));
  const std::string too_large = fmt::format("{}: the {} is larger than 1 MiB, the limit for TOML input", name, what);
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxTomlFileBytes) throw TomlInputError(too_large);
  // Read at most one byte past the limit: a file that grows after fstat (or a /proc file that
  // reports size 0) is still bounded. The buffer starts at the size fstat gave (a megabyte of
  // zeros was a whole percent of a short run) and doubles should the file have grown.
  const std::size_t bound = kMaxTomlFileBytes + 1;
  std::string text(std::min(bound, std::max<std::size_t>(static_cast<std::size_t>(st.st_size) + 1, 4096)), '\0');
  std::size_t size = 0;
  while (size < bound) {
    if (size == text.size()) text.resize(std::min(bound, 2 * text.size()), '\0');
    const ssize_t n = ::read(in.fd, text.data() + size, text.size() - size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw TomlInputError(fmt::format("{}: cannot read the {} ({})", name, what, std::strerror(errno)));
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  if (size > kMaxTomlFileBytes) throw TomlInputError(too_large);
  text.resize(size);
  if (auto deep = find_deep_nesting(text))
    throw TomlInputError(fmt::format("{}:{}: {}", name, deep->line, deep->description));
  return text;
}

}  // namespace deltasim
