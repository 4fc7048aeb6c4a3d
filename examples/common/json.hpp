// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The examples' JSON value (docs/examples.md): built as with nlohmann/json, which the toolkit compiles
// once (common/json.cpp), so that an example does not compile nlohmann/json itself. Not library API.

#include <cstddef>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace example {

/// A JSON value: null, a bool, a number, a string, an array or an object (members in insertion
/// order). As in nlohmann/json, `{{"key", value}, ...}` is an object and any other `{a, b, ...}` an
/// array. Numbers are written in their shortest round-trip form (0.1, not 0.10000000000000001) and a
/// non-finite number as null.
class JsonValue {
 public:
  JsonValue();                      // NOLINT: null
  JsonValue(std::nullptr_t);        // NOLINT: null
  JsonValue(bool b);                // NOLINT: implicit by design, as nlohmann/json
  JsonValue(double x);              // NOLINT
  JsonValue(int i);                 // NOLINT
  JsonValue(long i);                // NOLINT
  JsonValue(long long i);           // NOLINT
  JsonValue(unsigned i);            // NOLINT
  JsonValue(unsigned long i);       // NOLINT
  JsonValue(unsigned long long i);  // NOLINT
  JsonValue(const char* s);         // NOLINT
  JsonValue(std::string_view s);    // NOLINT
  JsonValue(const std::string& s);  // NOLINT
  /// An array of the items of `v`, each converted as above.
  template <class T>
  JsonValue(const std::vector<T>& v) : JsonValue(array()) {  // NOLINT
    for (const T& x : v) push_back(JsonValue(x));
  }
  JsonValue(std::initializer_list<JsonValue> items);  // NOLINT
  JsonValue(const JsonValue& other);
  JsonValue(JsonValue&& other);
  JsonValue& operator=(const JsonValue& other);
  JsonValue& operator=(JsonValue&& other);
  ~JsonValue();

  /// An empty array.
  [[nodiscard]] static JsonValue array();
  /// An empty object.
  [[nodiscard]] static JsonValue object();
  /// Appends `value` to an array (a null value becomes an array first).
  void push_back(const JsonValue& value);
  /// Sets the member `key` of an object to `value` (a null value becomes an object first).
  void set(const std::string& key, const JsonValue& value);
  /// The JSON text; `indent` >= 0 pretty-prints with that many spaces per level.
  [[nodiscard]] std::string dump(int indent = -1) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace example
