#include "scenario/scenario_edit.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "common/toml/toml_reader.hpp"

namespace scole {

namespace {

std::vector<std::string> split(const std::string& key, const std::string& where) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (parts.empty() || key.back() == '.')
    input_error(where, "key '" + key + "': expected a dotted key like controller.R");
  for (const auto& p : parts)
    if (p.empty()) input_error(where, "key '" + key + "' has an empty part");
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

toml::table parse(const std::string& text, const std::string& where) {
  try {
    return toml::parse(text, where);
  } catch (const toml::parse_error& e) {
    input_error(where, "TOML syntax error: " + std::string(e.description()));
  }
}

std::string dump(const toml::table& t) {
  std::ostringstream os;
  os << t << "\n";
  return os.str();
}

// The node that holds the last part of the key (a table or an array), made on the way.
toml::node* parent_of(toml::table& root, const std::vector<std::string>& parts,
                      const std::string& key, const std::string& where) {
  toml::node* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (auto* t = cur->as_table()) {
      if (!t->contains(p)) t->insert(p, toml::table{});
      cur = t->get(p);
    } else if (auto* a = cur->as_array()) {
      if (!is_index(p) || std::stoul(p) >= a->size())
        input_error(where, "key '" + key + "': '" + p + "' is not an index of " +
                               std::to_string(a->size()) + " elements");
      cur = a->get(std::stoul(p));
    } else {
      input_error(where, "key '" + key + "': '" + parts[i - 1] + "' is a value, not a table");
    }
  }
  return cur;
}

}  // namespace

std::string set_scenario_key(const std::string& text, const std::string& key,
                             const toml::node& value, const std::string& where) {
  toml::table root = parse(text, where);
  const auto parts = split(key, where);
  toml::node* parent = parent_of(root, parts, key, where);
  const std::string& last = parts.back();
  auto set = [&](auto&& v) {
    if (auto* t = parent->as_table()) {
      t->insert_or_assign(last, std::forward<decltype(v)>(v));
    } else if (auto* a = parent->as_array()) {
      if (!is_index(last) || std::stoul(last) >= a->size())
        input_error(where, "key '" + key + "': '" + last + "' is not an index");
      a->replace(a->cbegin() + static_cast<long>(std::stoul(last)), std::forward<decltype(v)>(v));
    } else {
      input_error(where, "key '" + key + "': not a table");
    }
  };
  value.visit([&](const auto& v) { set(v); });
  return dump(root);
}

std::string set_scenario_key(const std::string& text, const std::string& key,
                             const std::string& value_toml, const std::string& where) {
  toml::table v;
  try {
    v = toml::parse("v = " + value_toml);
  } catch (const toml::parse_error& e) {
    input_error(where, "key '" + key + "': value " + value_toml + " is not a TOML value (" +
                           std::string(e.description()) + ")");
  }
  return set_scenario_key(text, key, *v.get("v"), where);
}

std::string get_scenario_key(const std::string& text, const std::string& key,
                             const std::string& where) {
  toml::table root = parse(text, where);
  const auto parts = split(key, where);
  const toml::node* cur = &root;
  for (const auto& p : parts) {
    const toml::node* next = nullptr;
    if (auto* t = cur->as_table())
      next = t->get(p);
    else if (auto* a = cur->as_array(); a && is_index(p))
      next = a->get(std::stoul(p));
    if (!next) input_error(where, "key '" + key + "' is not in the scenario");
    cur = next;
  }
  std::ostringstream os;
  cur->visit([&](const auto& v) { os << v; });
  return os.str();
}

}  // namespace scole
