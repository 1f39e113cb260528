// `--index plugin:path=/abs/x.so[,key=value,...]`: a back end from a shared
// library its user built against indexes/plugin_abi.h, loaded with dlopen.
// The library's index is wrapped so that whatever it throws becomes an
// InputError naming the plugin, its searches are serialized when it says it
// is not concurrent, and the library stays loaded while any index from it
// lives. The wrapper is what pmlab sees: name() "plugin", spec() the path and
// every parameter the plugin read, so make_index(spec()) makes it again.
#include <dlfcn.h>

#include <algorithm>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <utility>

#include "base/error.h"
#include "indexes/plugin_abi.h"

namespace pmlab {

namespace {

const char* const kPathDoc =
    "the plugin's shared library, an absolute path (relative ones are refused so that a sweep "
    "row names one file whatever directory it runs in)";

// One dlopen of the library, dlclosed when the last index made from it is gone.
class Library {
 public:
  explicit Library(std::string path) : path_(std::move(path)) {
    dlerror();
    handle_ = dlopen(path_.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) throw InputError("index plugin " + path_ + ": cannot load it: " + last_error());
  }
  ~Library() { dlclose(handle_); }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  template <class F>
  F symbol(const char* name) const {
    dlerror();
    void* p = dlsym(handle_, name);
    const std::string why = last_error();
    if (!p)
      throw InputError("index plugin " + path_ + ": no function " + name +
                       " (a plugin exports pmlab_index_abi_version, pmlab_index_create and "
                       "pmlab_index_destroy as extern \"C\"; see indexes/plugin_abi.h)" +
                       (why.empty() ? "" : ": " + why));
    return reinterpret_cast<F>(p);
  }

  const std::string& path() const { return path_; }

 private:
  static std::string last_error() {
    const char* e = dlerror();
    return e ? e : "";
  }
  std::string path_;
  void* handle_ = nullptr;
};

// pmlab_index_params over a SpecReader: the plugin's parameters are declared
// in the reader (so listings and unknown-key messages include them) and their
// values as given, or their defaults, kept for the wrapper's spec(). The
// callbacks must not throw: the first error is kept and rethrown by
// rethrow() once the plugin's function has returned.
class HostParams {
 public:
  explicit HostParams(SpecReader& reader)
      : reader_(reader), table_{this, number, integer, unsigned_integer, string} {}
  HostParams(const HostParams&) = delete;
  HostParams& operator=(const HostParams&) = delete;

  const pmlab_index_params* table() const { return &table_; }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }
  // key=value of each parameter read, in the order first read.
  const std::vector<std::pair<std::string, std::string>>& values() const { return values_; }

 private:
  template <class T, class Read>
  T read(const char* key, const char* doc, T fallback, Read read_value) noexcept {
    try {
      if (!key || !*key) throw UsageError("index plugin: a parameter without a key was read");
      if (std::string(key) == "path")
        throw UsageError("index plugin: the plugin reads a parameter 'path', which is pmlab's");
      T v = read_value(doc ? doc : "");
      record(key);
      return v;
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      return fallback;
    }
  }

  void record(const std::string& key) {
    for (const auto& kv : values_)
      if (kv.first == key) return;
    const std::vector<SpecParam>& asked = reader_.asked();
    auto p =
        std::find_if(asked.begin(), asked.end(), [&](const SpecParam& s) { return s.key == key; });
    // The text given (or the default's): the spec round-trips what was given.
    values_.emplace_back(key, reader_.string(key, p == asked.end() ? "" : p->fallback));
  }

  static HostParams& self(void* context) { return *static_cast<HostParams*>(context); }
  static double number(void* c, const char* key, double fallback, const char* doc) {
    return self(c).read(key, doc, fallback, [&](const std::string& d) {
      return self(c).reader_.number(key, fallback, d);
    });
  }
  static int64_t integer(void* c, const char* key, int64_t fallback, const char* doc) {
    return self(c).read(key, doc, fallback, [&](const std::string& d) {
      return int64_t(self(c).reader_.integer(key, long(fallback), d));
    });
  }
  static uint64_t unsigned_integer(void* c, const char* key, uint64_t fallback, const char* doc) {
    return self(c).read(key, doc, fallback, [&](const std::string& d) {
      return self(c).reader_.unsigned_integer(key, fallback, d);
    });
  }
  static const char* string(void* c, const char* key, const char* fallback, const char* doc) {
    HostParams& h = self(c);
    const char* safe = fallback ? fallback : "";
    return h.read(key, doc, safe, [&](const std::string& d) {
      h.strings_.push_back(h.reader_.string(key, safe, d));
      return h.strings_.back().c_str();
    });
  }

  SpecReader& reader_;
  pmlab_index_params table_;
  std::exception_ptr error_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::deque<std::string> strings_;  // stable addresses for string()'s results
};

struct Destroy {
  pmlab_index_destroy_fn destroy;
  void operator()(plugin::Index* index) const { destroy(index); }
};
using Owned = std::unique_ptr<plugin::Index, Destroy>;

// Runs one call into the plugin; what it throws becomes an InputError (a
// UsageError where `usage`, for parameters) naming the plugin and the call.
template <class F>
auto guarded(const std::string& who, const char* call, F f, bool usage = false) -> decltype(f()) {
  try {
    return f();
  } catch (const UsageError& e) {
    if (usage) throw UsageError(who + ": " + e.what());
    throw InputError(who + ": " + call + " failed: " + e.what());
  } catch (const std::exception& e) {
    throw InputError(who + ": " + call + " failed: " + e.what());
  } catch (...) {
    throw InputError(who + ": " + call + " threw an exception that is not a std::exception");
  }
}

class PluginIndex final : public PointIndex {
 public:
  PluginIndex(std::shared_ptr<const Library> library, Owned index,
              std::vector<std::pair<std::string, std::string>> build_values)
      : library_(std::move(library)),
        index_(std::move(index)),
        who_("index plugin " + library_->path()),
        build_values_(std::move(build_values)) {
    // Fixed properties, asked once.
    const std::string own = guarded(who_, "name()", [&] { return index_->name(); });
    who_ = "index plugin " + own + " (" + library_->path() + ")";
    exact_ = guarded(who_, "exact()", [&] { return index_->exact(); });
    concurrent_ = guarded(who_, "concurrent()", [&] { return index_->concurrent(); });
    library_name_ = guarded(who_, "library()", [&] { return index_->library(); });
    counts_nodes_ = guarded(who_, "counts_nodes()", [&] { return index_->counts_nodes(); });
    counts_distances_ =
        guarded(who_, "counts_distances()", [&] { return index_->counts_distances(); });
  }

  void build(const Vec3f* points, size_t n) override {
    guarded(who_, "build", [&] { index_->build(points, n); });
  }

  void set_query_params(SpecReader& params) override {
    // A query spec may name the path again (plugin:path=/x.so,key=value): this one.
    const auto given = params.unasked();
    if (std::any_of(given.begin(), given.end(),
                    [](const auto& kv) { return kv.first == "path"; })) {
      const std::string path = params.string("path", "", kPathDoc);
      if (path != library_->path())
        throw UsageError("query parameters for plugin " + path + ", not this index's plugin, " +
                         library_->path());
    }
    HostParams host(params);
    guarded(
        who_, "query_params",
        [&] {
          plugin::Params p(host.table());
          index_->query_params(p);
        },
        true);
    host.rethrow();
    query_values_ = host.values();
  }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    std::unique_lock<std::mutex> lock(serial_mutex(), std::defer_lock);
    if (!concurrent_) lock.lock();
    guarded(who_, "knn", [&] { index_->knn(q, k, r2max, out, stats); });
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    std::unique_lock<std::mutex> lock(serial_mutex(), std::defer_lock);
    if (!concurrent_) lock.lock();
    guarded(who_, "radius", [&] { index_->radius(q, r2max, out, stats); });
  }

  std::vector<uint32_t> order() const override {
    return guarded(who_, "order()", [&] { return index_->order(); });
  }
  size_t memory_bytes() const override {
    return guarded(who_, "memory_bytes()", [&] { return index_->memory_bytes(); });
  }
  bool exact() const override { return exact_; }
  // False: its searches are serialized here, and measurements say so.
  bool concurrent() const override { return concurrent_; }
  std::string library() const override { return library_name_; }
  bool counts_nodes() const override { return counts_nodes_; }
  bool counts_distances() const override { return counts_distances_; }

  std::string name() const override { return "plugin"; }
  std::string spec() const override {
    std::string s = "plugin:path=" + library_->path();
    for (const auto* values : {&build_values_, &query_values_})
      for (const auto& [k, v] : *values) s += "," + k + "=" + v;
    return s;
  }

 private:
  // Declared first: released last, after the plugin's object is destroyed.
  std::shared_ptr<const Library> library_;
  Owned index_;
  std::string who_;
  std::vector<std::pair<std::string, std::string>> build_values_, query_values_;
  bool exact_ = true, concurrent_ = true, counts_nodes_ = true, counts_distances_ = true;
  std::string library_name_;

  // One for the process, not one an index: a plugin that is not concurrent
  // keeps its search state in globals, which every index from it (and from
  // another load of the same file) shares; as ANN's searches do.
  static std::mutex& serial_mutex() {
    static std::mutex m;
    return m;
  }
};

}  // namespace

std::unique_ptr<PointIndex> make_plugin(SpecReader& params) {
  const std::string path = params.string("path", "", kPathDoc);
  if (path.empty())
    throw UsageError("index plugin: path is required (plugin:path=/abs/x.so[,key=value,...])");
  if (path.front() != '/')
    throw UsageError("index plugin: path '" + path +
                     "' is not absolute: give the library's absolute path (relative paths are "
                     "refused so that a sweep row names one file)");

  auto library = std::make_shared<const Library>(path);
  const auto version = library->symbol<pmlab_index_abi_version_fn>("pmlab_index_abi_version");
  const auto create = library->symbol<pmlab_index_create_fn>("pmlab_index_create");
  const auto destroy = library->symbol<pmlab_index_destroy_fn>("pmlab_index_destroy");
  const uint32_t theirs = version();
  if (theirs != PMLAB_INDEX_ABI_VERSION)
    throw InputError("index plugin " + path + ": built for plugin ABI version " +
                     std::to_string(theirs) + ", this pmlab's is " +
                     std::to_string(PMLAB_INDEX_ABI_VERSION) +
                     ": rebuild it against this pmlab's indexes/plugin_abi.h");

  HostParams host(params);
  char error[1024] = "";
  plugin::Index* made = nullptr;
  const int rc = guarded("index plugin " + path, "pmlab_index_create",
                         [&] { return create(host.table(), &made, error, sizeof error); });
  Owned index(made, Destroy{destroy});  // destroyed before `library` is released
  host.rethrow();                       // a bad value the plugin read
  if (rc == PMLAB_INDEX_USAGE_ERROR) throw UsageError("index plugin " + path + ": " + error);
  if (rc != PMLAB_INDEX_OK)
    throw InputError("index plugin " + path +
                     ": pmlab_index_create failed: " + (*error ? error : "(no message)"));
  if (!index) throw InputError("index plugin " + path + ": pmlab_index_create made no index");
  return std::make_unique<PluginIndex>(std::move(library), std::move(index), host.values());
}

}  // namespace pmlab
