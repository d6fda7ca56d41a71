// Reading TOML files with errors that name the file, the key and the value (toml++). Every
// input file (a scenario, a model, a sweep) reports its errors through here as
// "<file>: <what is wrong>"; a key read with Reader as "<file>: '<table.key>' = <value>: ...".
#pragma once

#include <sys/stat.h>
#include <toml++/toml.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/text/number.hpp"

namespace scole {

// The whole of an input file (a scenario or a model): only a regular file of at most
// `max_bytes` is read, so a device or a FIFO named by mistake is an error, never a hang.
inline std::string read_input_file(const std::string& path, const std::string& what,
                                   std::size_t max_bytes = std::size_t{1} << 20) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::invalid_argument(path + ": cannot open " + what);
  if (!S_ISREG(st.st_mode))
    throw std::invalid_argument(path + ": the " + what + " is not a regular file");
  if (static_cast<std::size_t>(st.st_size) > max_bytes)
    throw std::invalid_argument(path + ": the " + what + " has " + std::to_string(st.st_size) +
                                " bytes; at most " + std::to_string(max_bytes) + " are read");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open " + what);
  std::string text(max_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_bytes)
    throw std::invalid_argument(path + ": the " + what + " has more than " +
                                std::to_string(max_bytes) + " bytes");
  return text;
}

// An error in an input file: the file's name, then what is wrong with it.
[[noreturn]] inline void input_error(const std::string& source, const std::string& msg) {
  throw std::invalid_argument(source + ": " + msg);
}

// A TOML syntax error: the line it is at and toml++'s description of it.
[[noreturn]] inline void syntax_error(const std::string& source, const toml::parse_error& e) {
  input_error(source, "TOML syntax error at line " + std::to_string(e.source().begin.line) + ": " +
                          std::string(e.description()));
}

// The text parsed as TOML, a syntax error reported as syntax_error() does.
inline toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    syntax_error(source, e);
  }
}

class Reader {
 public:
  Reader(const toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& msg) const { input_error(source_, msg); }

  const toml::table& table(const std::string& key) const {
    const toml::node* n = root_.get(key);
    if (!n) fail("missing table [" + key + "]");
    if (!n->is_table()) fail("'" + key + "' = " + show(*n) + ": must be a table");
    return *n->as_table();
  }
  bool has(const std::string& key) const { return root_.get(key) != nullptr; }
  const toml::table& root() const { return root_; }
  const std::string& source() const { return source_; }
  bool boolean(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto b = n->as_boolean();
    if (!b) fail("'" + full + "' = " + show(*n) + ": must be true or false");
    return b->get();
  }
  // Optional variants: the default when the key is absent, an error when it is malformed.
  double number_or(const toml::table& t, const std::string& tname, const std::string& key,
                   double def) const {
    return t.get(key) ? number(t, tname, key) : def;
  }
  long long integer_or(const toml::table& t, const std::string& tname, const std::string& key,
                       long long def) const {
    return t.get(key) ? integer(t, tname, key) : def;
  }
  std::string string_or(const toml::table& t, const std::string& tname, const std::string& key,
                        const std::string& def) const {
    return t.get(key) ? string(t, tname, key) : def;
  }
  bool boolean_or(const toml::table& t, const std::string& tname, const std::string& key,
                  bool def) const {
    return t.get(key) ? boolean(t, tname, key) : def;
  }
  const toml::table* table_opt(const std::string& key) const {
    const toml::node* n = root_.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail("'" + key + "' = " + show(*n) + ": must be a table");
    return n->as_table();
  }

  // Every top-level key one of `tables`, else an error naming the first other.
  void only_tables(std::initializer_list<const char*> tables) const {
    std::set<std::string> allowed(tables.begin(), tables.end());
    for (const auto& [k, v] : root_)
      if (!allowed.count(std::string(k.str())))
        fail("unknown table [" + quote_key(std::string(k.str())) + "]");
  }
  // Calls fn(table, "key[i]") for each table of the array of tables [[key]], if present.
  template <class F>
  void each_table(const char* key, F&& fn) const {
    const toml::node* n = root_.get(key);
    if (!n) return;
    const toml::array* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables())
      fail(std::string("'") + key + "' must be an array of tables [[" + key + "]]");
    for (size_t i = 0; i < arr->size(); ++i)
      fn(*arr->get(i)->as_table(), std::string(key) + "[" + std::to_string(i) + "]");
  }
  // The option named `v` (the value of key `full`), else an error listing what is expected.
  template <class E>
  E one_of(const std::string& full, const std::string& v,
           std::initializer_list<std::pair<const char*, E>> options,
           const std::string& expected) const {
    for (const auto& [name, e] : options)
      if (v == name) return e;
    fail("'" + full + "' = \"" + v + "\": expected " + expected);
  }

  void only(const toml::table& t, const std::string& tname,
            std::initializer_list<const char*> keys) const {
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& [k, v] : t)
      if (!allowed.count(std::string(k.str())))
        fail("unknown key '" + tname + "." + quote_key(std::string(k.str())) + "'");
  }

  double number(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    double v;
    if (auto f = n->as_floating_point())
      v = f->get();
    else if (auto i = n->as_integer())
      v = static_cast<double>(i->get());
    else
      fail("'" + full + "' = " + show(*n) + ": must be a number");
    if (!std::isfinite(v)) fail("'" + full + "' = " + num(v) + ": must be finite");
    return v;
  }
  // A finite number in [lo, hi], else an error naming the key and the value.
  double number_in(const toml::table& t, const std::string& tname, const std::string& key,
                   double lo, double hi) const {
    const double v = number(t, tname, key);
    if (!(v >= lo && v <= hi))
      fail("'" + tname + "." + key + "' = " + num(v) + ": expected a number in [" + num(lo) + ", " +
           num(hi) + "]");
    return v;
  }
  double number_in_or(const toml::table& t, const std::string& tname, const std::string& key,
                      double lo, double hi, double def) const {
    return t.get(key) ? number_in(t, tname, key, lo, hi) : def;
  }
  // An integer, exactly as written (64 bits); a float such as 1.5 or 2.0 is an error.
  long long integer(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto i = n->as_integer();
    if (!i) fail("'" + full + "' = " + show(*n) + ": must be an integer");
    return i->get();
  }
  // An integer in [lo, hi], else an error naming the key and the value.
  long long integer_in(const toml::table& t, const std::string& tname, const std::string& key,
                       long long lo, long long hi) const {
    const long long v = integer(t, tname, key);
    if (v < lo || v > hi)
      fail("'" + tname + "." + key + "' = " + std::to_string(v) + ": expected an integer in [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  long long integer_in_or(const toml::table& t, const std::string& tname, const std::string& key,
                          long long lo, long long hi, long long def) const {
    return t.get(key) ? integer_in(t, tname, key, lo, hi) : def;
  }
  std::string string(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto s = n->as_string();
    if (!s) fail("'" + full + "' = " + show(*n) + ": must be a string");
    return s->get();
  }
  std::vector<double> numbers(const toml::table& t, const std::string& tname,
                              const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto arr = n->as_array();
    if (!arr) fail("'" + full + "' = " + show(*n) + ": must be an array of numbers");
    std::vector<double> out;
    for (size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      double v;
      if (auto f = e.as_floating_point())
        v = f->get();
      else if (auto iv = e.as_integer())
        v = static_cast<double>(iv->get());
      else
        fail("'" + full + "[" + std::to_string(i) + "]' = " + show(e) + ": must be a number");
      if (!std::isfinite(v))
        fail("'" + full + "[" + std::to_string(i) + "]' = " + num(v) + ": must be finite");
      out.push_back(v);
    }
    return out;
  }
  std::vector<std::string> strings(const toml::table& t, const std::string& tname,
                                   const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto arr = n->as_array();
    if (!arr) fail("'" + full + "' = " + show(*n) + ": must be an array of strings");
    std::vector<std::string> out;
    for (size_t i = 0; i < arr->size(); ++i) {
      auto e = arr->get(i)->as_string();
      if (!e)
        fail("'" + full + "[" + std::to_string(i) + "]' = " + show(*arr->get(i)) +
             ": must be a string");
      out.push_back(e->get());
    }
    return out;
  }

  // A name safe in a file name, a CSV header and a DDS run id: 1 to `max_len` characters of
  // [A-Za-z0-9._-], not starting with '.'.
  const std::string& safe_name(const std::string& full, const std::string& v,
                               size_t max_len = 64) const {
    if (v.empty() || v.size() > max_len)
      fail("'" + full + "' = " + quote(v) + ": expected 1 to " + std::to_string(max_len) +
           " characters");
    if (v[0] == '.') fail("'" + full + "' = " + quote(v) + ": must not start with '.'");
    for (char ch : v)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
        fail("'" + full + "' = " + quote(v) + ": only letters, digits, '.', '_' and '-'");
    return v;
  }

  // A value as TOML-like text for a message (strings quoted, control characters escaped).
  static std::string show(const toml::node& n) {
    if (auto s = n.as_string()) return quote(s->get());
    if (auto f = n.as_floating_point()) return num(f->get());
    if (auto i = n.as_integer()) return std::to_string(i->get());
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    if (n.is_array()) return "an array";
    if (n.is_table()) return "a table";
    return "a date or time";
  }
  static std::string quote(const std::string& v) { return "\"" + quote_key(v) + "\""; }
  // Printable text of a key or value: control characters escaped, at most 80 bytes.
  static std::string quote_key(const std::string& v) {
    std::string o;
    for (size_t i = 0; i < v.size() && i < 80; ++i) {
      const unsigned char c = static_cast<unsigned char>(v[i]);
      if (c == '"' || c == '\\') {
        o += '\\';
        o += static_cast<char>(c);
      } else if (c < 0x20 || c == 0x7f) {
        static const char* hex = "0123456789abcdef";
        o += "\\x";
        o += hex[c >> 4];
        o += hex[c & 15];
      } else {
        o += static_cast<char>(c);
      }
    }
    if (v.size() > 80) o += "...";
    return o;
  }

 private:
  const toml::table& root_;
  std::string source_;
};

}  // namespace scole
