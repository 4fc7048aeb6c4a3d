// SPDX-License-Identifier: BSD-3-Clause
// The examples' JSON value on nlohmann/json, compiled once for every example (json.hpp).

#include "common/json.hpp"

#include <algorithm>
#include <utility>

#include <nlohmann/json.hpp>

namespace example {

struct JsonValue::Impl {
  nlohmann::ordered_json j;
};

JsonValue::JsonValue() : impl_(std::make_unique<Impl>()) {}
JsonValue::JsonValue(std::nullptr_t) : JsonValue() {}
JsonValue::JsonValue(bool b) : impl_(std::make_unique<Impl>(Impl{b})) {}
JsonValue::JsonValue(double x) : impl_(std::make_unique<Impl>(Impl{x})) {}
JsonValue::JsonValue(int i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(long i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(long long i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(unsigned i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(unsigned long i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(unsigned long long i) : impl_(std::make_unique<Impl>(Impl{i})) {}
JsonValue::JsonValue(const char* s) : impl_(std::make_unique<Impl>(Impl{std::string(s)})) {}
JsonValue::JsonValue(std::string_view s) : impl_(std::make_unique<Impl>(Impl{std::string(s)})) {}
JsonValue::JsonValue(const std::string& s) : impl_(std::make_unique<Impl>(Impl{s})) {}

// nlohmann/json's rule: a list whose every item is a pair [string, value] is an object.
JsonValue::JsonValue(std::initializer_list<JsonValue> items) : JsonValue() {
  const bool is_object = std::all_of(items.begin(), items.end(), [](const JsonValue& v) {
    return v.impl_->j.is_array() && v.impl_->j.size() == 2 && v.impl_->j[0].is_string();
  });
  impl_->j = is_object ? nlohmann::ordered_json::object() : nlohmann::ordered_json::array();
  for (const JsonValue& v : items) {
    if (is_object)
      impl_->j[v.impl_->j[0].get<std::string>()] = v.impl_->j[1];
    else
      impl_->j.push_back(v.impl_->j);
  }
}

JsonValue::JsonValue(const JsonValue& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
// A moved-from value is null, as a moved-from nlohmann/json value.
JsonValue::JsonValue(JsonValue&& other) : JsonValue() { impl_->j = std::move(other.impl_->j); }
JsonValue& JsonValue::operator=(const JsonValue& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
JsonValue& JsonValue::operator=(JsonValue&& other) {
  impl_->j = std::move(other.impl_->j);
  return *this;
}
JsonValue::~JsonValue() = default;

JsonValue JsonValue::array() {
  JsonValue v;
  v.impl_->j = nlohmann::ordered_json::array();
  return v;
}

JsonValue JsonValue::object() {
  JsonValue v;
  v.impl_->j = nlohmann::ordered_json::object();
  return v;
}

void JsonValue::push_back(const JsonValue& value) { impl_->j.push_back(value.impl_->j); }

void JsonValue::set(const std::string& key, const JsonValue& value) { impl_->j[key] = value.impl_->j; }

std::string JsonValue::dump(int indent) const { return impl_->j.dump(indent); }

}  // namespace example
