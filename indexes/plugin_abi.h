// The contract between pmlab and an index back end built as a shared library
// (`--index plugin:path=/abs/x.so[,key=value,...]`, indexes/plugin.cpp). A
// plugin includes this header (which includes indexes/index.h), derives its
// index from pmlab::plugin::Index and exports three extern "C" functions:
//
//   uint32_t pmlab_index_abi_version(void);   // return PMLAB_INDEX_ABI_VERSION
//   int pmlab_index_create(const pmlab_index_params* params, pmlab::plugin::Index** out,
//                          char* error, size_t error_size);
//                                             // return pmlab::plugin::create<YourIndex>(...)
//   void pmlab_index_destroy(pmlab::plugin::Index* index);   // delete index
//
// It links nothing of pmlab: parameters are read through a table of host
// callbacks (pmlab_index_params) rather than pmlab::SpecReader, whose
// functions live in pmlab's executables, which export no symbols. Everything
// here is inline. docs/indexes.md "Writing a plugin" has the steps.
//
// ABI rule: PMLAB_INDEX_ABI_VERSION changes whenever the layout of anything a
// plugin and pmlab share changes: this header's structs and classes, and
// indexes/index.h (Neighbor, QueryStats, PointIndex's virtual functions, their
// order or signatures). pmlab refuses a plugin built for another version,
// naming both. Objects cross the boundary as C++ (std::vector, std::string):
// build the plugin with the compiler and standard library pmlab was built with.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>

#include "base/error.h"
#include "indexes/index.h"

#define PMLAB_INDEX_ABI_VERSION 1u

// Reminders, not guarantees (a changed virtual function is not caught): a
// layout change needs a new PMLAB_INDEX_ABI_VERSION.
static_assert(sizeof(pmlab::Neighbor) == 8, "indexes/index.h changed: bump the plugin ABI");
static_assert(sizeof(pmlab::QueryStats) == 24, "indexes/index.h changed: bump the plugin ABI");

extern "C" {

// pmlab's parameter reader, as C callbacks over its opaque `context`. Each
// call declares the parameter (its key, type, default and doc: what `pmlab
// knn --list` shows and what unknown keys are refused against) and returns
// the value given, or the fallback. The callbacks never throw: a bad value is
// recorded and refused by pmlab after the plugin's function returns (the
// fallback is returned meanwhile). `string`'s result lives until that
// function returns: copy it.
struct pmlab_index_params {
  void* context;
  double (*number)(void* context, const char* key, double fallback, const char* doc);
  int64_t (*integer)(void* context, const char* key, int64_t fallback, const char* doc);
  uint64_t (*unsigned_integer)(void* context, const char* key, uint64_t fallback, const char* doc);
  const char* (*string)(void* context, const char* key, const char* fallback, const char* doc);
};

// pmlab_index_create's results.
enum {
  PMLAB_INDEX_OK = 0,
  PMLAB_INDEX_INPUT_ERROR = 1,  // the plugin failed (pmlab exits 1)
  PMLAB_INDEX_USAGE_ERROR = 2,  // a bad parameter (pmlab exits 2)
};

}  // extern "C"

namespace pmlab::plugin {

// The build (or query) parameters, read like pmlab::SpecReader's: give each
// a doc string.
class Params {
 public:
  explicit Params(const pmlab_index_params* table) : t_(table) {}
  double number(const std::string& key, double fallback, const std::string& doc) const {
    return t_->number(t_->context, key.c_str(), fallback, doc.c_str());
  }
  int64_t integer(const std::string& key, int64_t fallback, const std::string& doc) const {
    return t_->integer(t_->context, key.c_str(), fallback, doc.c_str());
  }
  uint64_t unsigned_integer(const std::string& key, uint64_t fallback,
                            const std::string& doc) const {
    return t_->unsigned_integer(t_->context, key.c_str(), fallback, doc.c_str());
  }
  std::string string(const std::string& key, const std::string& fallback,
                     const std::string& doc) const {
    return t_->string(t_->context, key.c_str(), fallback.c_str(), doc.c_str());
  }

 private:
  const pmlab_index_params* t_;
};

// A plugin's index: PointIndex (build, knn, radius, memory_bytes, name and
// the optional ones), with its query parameters read through Params. pmlab
// wraps it: the wrapper's name() is "plugin" and its spec() is
// "plugin:path=...,key=value,..." with every parameter read, so a plugin's
// name() (its own, e.g. "brute-soa") is for messages.
class Index : public PointIndex {
 public:
  // Query parameters: read each one with its default on every call (pmlab
  // lists them by calling this with none given).
  virtual void query_params(Params& params) { (void)params; }

  // pmlab calls query_params, not these (SpecReader's functions are pmlab's).
  void set_query_params(SpecReader&) final {}
  std::string spec() const final { return name(); }
};

// Throw this from a constructor or query_params for a bad parameter value
// (exit 2); any other exception means the plugin failed (exit 1).
using pmlab::UsageError;

// The body of pmlab_index_create: constructs T(Params&) and catches every
// exception, which must not cross the C boundary, into `error`.
template <class T>
int create(const pmlab_index_params* params, Index** out, char* error, size_t error_size) noexcept {
  auto say = [&](const char* what) {
    if (error_size == 0) return;
    std::strncpy(error, what, error_size - 1);
    error[error_size - 1] = '\0';
  };
  *out = nullptr;
  try {
    Params p(params);
    *out = new T(p);
    return PMLAB_INDEX_OK;
  } catch (const UsageError& e) {
    say(e.what());
    return PMLAB_INDEX_USAGE_ERROR;
  } catch (const std::exception& e) {
    say(e.what());
  } catch (...) {
    say("an exception that is not a std::exception");
  }
  return PMLAB_INDEX_INPUT_ERROR;
}

}  // namespace pmlab::plugin

// The three functions' types, for pmlab's dlsym.
using pmlab_index_abi_version_fn = uint32_t (*)();
using pmlab_index_create_fn = int (*)(const pmlab_index_params*, pmlab::plugin::Index**, char*,
                                      size_t);
using pmlab_index_destroy_fn = void (*)(pmlab::plugin::Index*);
