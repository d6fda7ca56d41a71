// Reading TOML files with errors that name the file and the key (toml++).
#pragma once

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace scole {

class Reader {
 public:
  Reader(const toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& msg) const {
    throw std::invalid_argument(source_ + ": " + msg);
  }

  const toml::table& table(const std::string& key) const {
    const toml::node* n = root_.get(key);
    if (!n) fail("missing table [" + key + "]");
    if (!n->is_table()) fail("'" + key + "' must be a table");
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
    if (!b) fail("'" + full + "' must be true or false");
    return b->get();
  }
  // Optional variants: the default when the key is absent, an error when it is malformed.
  double number_or(const toml::table& t, const std::string& tname, const std::string& key,
                   double def) const {
    return t.get(key) ? number(t, tname, key) : def;
  }
  int integer_or(const toml::table& t, const std::string& tname, const std::string& key,
                 int def) const {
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
    if (!n->is_table()) fail("'" + key + "' must be a table");
    return n->as_table();
  }

  void only(const toml::table& t, const std::string& tname,
            std::initializer_list<const char*> keys) const {
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& [k, v] : t)
      if (!allowed.count(std::string(k.str())))
        fail("unknown key '" + tname + "." + std::string(k.str()) + "'");
  }

  double number(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    double v;
    if (auto f = n->as_floating_point()) v = f->get();
    else if (auto i = n->as_integer()) v = static_cast<double>(i->get());
    else fail("'" + full + "' must be a number");
    if (!std::isfinite(v)) fail("'" + full + "' is not finite (NaN or inf)");
    return v;
  }
  int integer(const toml::table& t, const std::string& tname, const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto i = n->as_integer();
    if (!i) fail("'" + full + "' must be an integer");
    return static_cast<int>(i->get());
  }
  std::string string(const toml::table& t, const std::string& tname,
                     const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto s = n->as_string();
    if (!s) fail("'" + full + "' must be a string");
    return s->get();
  }
  std::vector<double> numbers(const toml::table& t, const std::string& tname,
                              const std::string& key) const {
    const toml::node* n = t.get(key);
    const std::string full = tname + "." + key;
    if (!n) fail("missing key '" + full + "'");
    auto arr = n->as_array();
    if (!arr) fail("'" + full + "' must be an array of numbers");
    std::vector<double> out;
    for (size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      double v;
      if (auto f = e.as_floating_point()) v = f->get();
      else if (auto iv = e.as_integer()) v = static_cast<double>(iv->get());
      else fail("'" + full + "[" + std::to_string(i) + "]' must be a number");
      if (!std::isfinite(v)) fail("'" + full + "[" + std::to_string(i) + "]' is not finite");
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
    if (!arr) fail("'" + full + "' must be an array of strings");
    std::vector<std::string> out;
    for (size_t i = 0; i < arr->size(); ++i) {
      auto e = arr->get(i)->as_string();
      if (!e) fail("'" + full + "[" + std::to_string(i) + "]' must be a string");
      out.push_back(e->get());
    }
    return out;
  }

 private:
  const toml::table& root_;
  std::string source_;
};


}  // namespace scole
