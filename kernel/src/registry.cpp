#include "rotorkit/registry.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace rk {

struct Registry::Entry {
  ModelInfo info;
  std::shared_ptr<void> factory;
};

Registry::Registry() = default;
Registry::~Registry() = default;

void Registry::begin_library(std::string plugin, std::string version, std::string library) {
  plugin_ = std::move(plugin);
  version_ = std::move(version);
  library_ = std::move(library);
}

void Registry::end_library() { plugin_.clear(), version_.clear(), library_.clear(); }

void Registry::add_entry(const std::string& interface, ModelDeclaration decl, std::shared_ptr<void> factory) {
  // One key, one meaning: a parameter declared twice would give both declarations one value.
  for (std::size_t i = 0; i < decl.params.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (decl.params[i].name == decl.params[j].name)
        throw Error(fmt::format("{} '{}' ({}) declares the parameter '{}' twice", interface, decl.name, library_.empty() ? "the kernel" : library_,
                                decl.params[i].name),
                    ExitCode::plugin_error);
  auto& table = tables_[interface];
  std::vector<std::string> names = decl.aliases;
  names.insert(names.begin(), decl.name);
  for (const auto& n : names) {
    const Entry* clash = nullptr;
    if (auto it = table.find(n); it != table.end()) clash = it->second.get();
    if (auto it = aliases_[interface].find(n); it != aliases_[interface].end()) clash = table.at(it->second).get();
    if (clash)
      throw Error(fmt::format("{} '{}' is registered twice: by {} and by {}", interface, n,
                              clash->info.library.empty() ? "the kernel" : clash->info.library,
                              library_.empty() ? "the kernel" : library_),
                  ExitCode::plugin_error);
  }
  for (std::size_t i = 1; i < names.size(); ++i) aliases_[interface][names[i]] = decl.name;
  auto entry = std::make_unique<Entry>();
  entry->info = ModelInfo{interface, std::move(decl), plugin_, version_, library_};
  entry->factory = std::move(factory);
  std::string key = entry->info.decl.name;
  table.emplace(key, std::move(entry));
}

const Registry::Entry& Registry::lookup(const std::string& interface, const std::string& name) const {
  auto t = tables_.find(interface);
  if (t != tables_.end()) {
    if (auto it = t->second.find(name); it != t->second.end()) return *it->second;
    if (auto a = aliases_.find(interface); a != aliases_.end())
      if (auto it = a->second.find(name); it != a->second.end()) return *t->second.at(it->second);
  }
  std::vector<std::string> valid;
  if (t != tables_.end())
    for (const auto& [n, e] : t->second) valid.push_back(n);
  std::string list;
  for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
  std::string near = closest_match(name, valid);
  throw Error(fmt::format("unknown {} type '{}'{}; valid types are: {}", interface, name,
                          near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                          list.empty() ? "none loaded" : list));
}

const ModelInfo& Registry::find(const std::string& interface, const std::string& name) const {
  return lookup(interface, name).info;
}

bool Registry::contains(const std::string& interface, const std::string& name) const {
  auto t = tables_.find(interface);
  if (t == tables_.end()) return false;
  if (t->second.count(name)) return true;
  auto a = aliases_.find(interface);
  return a != aliases_.end() && a->second.count(name);
}

std::shared_ptr<void> Registry::factory(const std::string& interface, const std::string& name) const {
  return lookup(interface, name).factory;
}

std::vector<const ModelInfo*> Registry::all() const {
  std::vector<const ModelInfo*> out;
  for (const auto& [i, t] : tables_)
    for (const auto& [n, e] : t) out.push_back(&e->info);
  return out;
}

std::vector<const ModelInfo*> Registry::from_library(const std::string& library) const {
  std::vector<const ModelInfo*> out;
  for (const auto* m : all())
    if (m->library == library) out.push_back(m);
  return out;
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::size_t d = distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

}  // namespace rk
