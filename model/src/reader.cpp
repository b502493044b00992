/// Reading model files: JSON text, `--set` overrides, load_model (validation and construction live in
/// reader_build.cpp).

#include "model/reader.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "json_checker.h"

namespace memdem::model {

namespace {

using nlohmann::json;

/// One step of an override path: an object key or an array index.
struct PathStep {
  bool is_index = false;
  std::string key;
  std::size_t index = 0;
};

/// `loads[0].force[2]` -> key loads, index 0, key force, index 2. Throws std::invalid_argument on bad syntax.
std::vector<PathStep> parse_path(const std::string& path) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  const std::size_t n = path.size();
  bool need_key = true;
  while (i < n) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1)
        throw std::invalid_argument("unclosed or empty [index]");
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.find_first_not_of("0123456789") != std::string::npos)
        throw std::invalid_argument("index \"" + digits + "\" is not a non-negative integer");
      if (steps.empty()) throw std::invalid_argument("an index needs a key before it");
      steps.push_back({true, "", std::stoul(digits)});
      i = close + 1;
      need_key = false;
    } else if (path[i] == '.') {
      if (need_key) throw std::invalid_argument("empty key");
      need_key = true;
      ++i;
    } else {
      if (!need_key) throw std::invalid_argument("expected '.' or '[' after an index");
      std::size_t j = i;
      while (j < n && path[j] != '.' && path[j] != '[') ++j;
      steps.push_back({false, path.substr(i, j - i), 0});
      i = j;
      need_key = false;
    }
  }
  if (steps.empty() || need_key) throw std::invalid_argument("empty key");
  return steps;
}

std::string path_prefix(const std::vector<PathStep>& steps, std::size_t upto) {
  std::string s;
  for (std::size_t k = 0; k < upto; ++k)
    s += steps[k].is_index ? "[" + std::to_string(steps[k].index) + "]" : (s.empty() ? "" : ".") + steps[k].key;
  return s;
}

/// Nesting deeper than this is refused while parsing: a model file nests about 5 levels, and deeper documents
/// would overflow the stack of the recursive printers and destructors (a 100000-deep array once crashed).
constexpr std::size_t kMaxJsonDepth = 256;

struct TooDeep {
  std::size_t depth;
};

/// json::parse with the depth limit (throws TooDeep, or json::parse_error / json::exception as parse does).
json parse_limited(const std::string& text) {
  const json::parser_callback_t cb = [](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        static_cast<std::size_t>(depth) >= kMaxJsonDepth)
      throw TooDeep{static_cast<std::size_t>(depth) + 1};
    return true;
  };
  return json::parse(text, cb);
}

std::string too_deep_message(const TooDeep& e) {
  return "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (value depth " +
         std::to_string(e.depth) + " reached; expected a model document, which nests about 5 levels)";
}

/// Optional objects of the schema that `--set` may create when the file leaves them out
/// (e.g. `--set output.vtk_interval=0.01`); validation then judges what was set.
constexpr const char* kOptionalBlocks[] = {"units",          "output",           "damping",
                                           "ground_motion",  "discretization",   "discretization.dem",
                                           "discretization.fem", "analysis.dem", "analysis.fem"};

bool is_optional_block(const std::string& path) {
  for (const char* b : kOptionalBlocks)
    if (path == b) return true;
  return false;
}

std::string optional_blocks_list() {
  std::string s;
  for (const char* b : kOptionalBlocks) s += (s.empty() ? "" : ", ") + std::string(b);
  return s;
}

void apply_override(json& doc, const Override& o, const std::string& file) {
  const std::string where = "--set " + o.path + "=" + o.value;
  std::vector<PathStep> steps;
  try {
    steps = parse_path(o.path);
  } catch (const std::invalid_argument& e) {
    throw InputError(file, where, std::string("bad override path: ") + e.what() +
                                       " (expected a dotted path such as loads[0].force[2])");
  }
  json value;
  try {
    value = parse_limited(o.value);
  } catch (const json::parse_error&) {
    value = o.value;  // not JSON: a string
  } catch (const TooDeep& e) {
    throw InputError(file, where, too_deep_message(e));
  } catch (const json::exception&) {  // a number literal beyond double range (1e400)
    throw InputError(file, where, "number out of range (value " + o.value +
                                      "; expected a finite number within double range, about 1.8e308)");
  }
  json* cur = &doc;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const bool last = k + 1 == steps.size();
    const PathStep& s = steps[k];
    const std::string here = path_prefix(steps, k + 1);
    const std::string parent = k == 0 ? "the document" : path_prefix(steps, k);
    if (s.is_index) {
      if (!cur->is_array())
        throw InputError(file, where, "bad override path: " + parent + " is not an array (value " +
                                          detail::format_json(*cur) + "; expected an array to index)");
      if (s.index >= cur->size())
        throw InputError(file, where, "bad override path: " + here + " does not exist (value index " +
                                          std::to_string(s.index) + "; expected < " +
                                          std::to_string(cur->size()) + ", the size of " + parent + ")");
      cur = &(*cur)[s.index];
    } else {
      if (!cur->is_object())
        throw InputError(file, where, "bad override path: " + parent + " is not an object (value " +
                                          detail::format_json(*cur) + "; expected an object with key " + s.key +
                                          ")");
      if (!cur->contains(s.key) && !last) {
        if (!is_optional_block(here) || steps[k + 1].is_index)
          throw InputError(file, where, "bad override path: " + here +
                                            " does not exist (expected an existing object or array on the way "
                                            "to the last key, or one of the optional blocks " +
                                            optional_blocks_list() + ")");
        (*cur)[s.key] = json::object();  // an optional block the file left out: --set creates it
      }
      cur = &(*cur)[s.key];
    }
  }
  *cur = std::move(value);
}

}  // namespace

Override parse_override(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", argument,
                     "bad override (value \"" + argument + "\"; expected PATH=VALUE, e.g. loads[0].force[2]=-450)");
  Override o{argument.substr(0, eq), argument.substr(eq + 1)};
  try {
    parse_path(o.path);
  } catch (const std::invalid_argument& e) {
    throw InputError("--set", argument, std::string("bad override path: ") + e.what() +
                                            " (expected a dotted path such as loads[0].force[2])");
  }
  return o;
}

namespace {

/// "line L, column C" (both from 1) of byte `pos` of `text`.
std::string line_column(const std::string& text, std::size_t pos) {
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(pos, text.size()));
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), end, '\n'));
  const std::size_t bol = pos == 0 ? std::string::npos : text.rfind('\n', pos - 1);
  return "line " + std::to_string(line) + ", column " +
         std::to_string(pos - (bol == std::string::npos ? 0 : bol + 1) + 1);
}

}  // namespace

nlohmann::json read_model_json(const std::filesystem::path& file, const std::vector<Override>& overrides) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw InputError(name, "", "cannot read the model file: it does not exist");
  if (std::filesystem::is_directory(file, ec))
    throw InputError(name, "", "cannot read the model file: it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "", "cannot open the model file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // A NUL byte ends nlohmann's input ("unexpected end of input" at column 1 for a binary file): say what it is.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    throw InputError(name, line_column(text, nul),
                     "the file is not JSON text: a NUL byte at byte offset " + std::to_string(nul) +
                         " (a binary file? expected a UTF-8 JSON model file)");
  }
  json doc;
  try {
    doc = parse_limited(text);
  } catch (const TooDeep& e) {
    throw InputError(name, "", too_deep_message(e));
  } catch (const json::parse_error& e) {
    // e.byte is the 1-based position of the offending character: report line and column.
    const std::string where = line_column(text, std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size()));
    std::string what = e.what();
    const std::size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(name, where, "JSON syntax error: " + what);
  } catch (const json::exception& e) {
    // e.g. out_of_range 406, a number literal beyond double range (1e400): no position, find the literal.
    std::string what = e.what();
    const std::size_t close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    std::string where;
    const std::size_t q1 = what.find('\''), q2 = what.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const std::size_t pos = text.find(what.substr(q1 + 1, q2 - q1 - 1));
      if (pos != std::string::npos) where = line_column(text, pos);
    }
    throw InputError(name, where, "JSON error: " + what + " (expected finite numbers within double range)");
  }
  for (const Override& o : overrides) apply_override(doc, o, name);
  return doc;
}

Model load_model(const std::filesystem::path& file, const std::vector<Override>& overrides) {
  const json doc = read_model_json(file, overrides);
  const std::filesystem::path base = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  Model m = model_from_json(doc, file.string(), base);
  m.source_file = file.string();
  return m;
}

}  // namespace memdem::model
