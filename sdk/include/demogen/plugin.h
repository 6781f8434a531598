// demogen/plugin.h: how a plugin library declares its plugins.
//
//   #include "demogen/plugin.h"
//   #include "demogen/simulator.h"
//
//   class MySimulator final : public demogen::Simulator {
//    public:
//     MySimulator(demogen::HostContext& host, MyConfig config);   // or, when creation can fail:
//     // static demogen::Expected<std::unique_ptr<MySimulator>> Create(demogen::HostContext&, MyConfig);
//     ...
//   };
//
//   DEMOGEN_PLUGIN(MySimulator, demogen::Simulator, MyConfig, "acme-sim", "1.0.0",
//                  "One-line description", DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
//   DEMOGEN_PLUGIN_LIBRARY();   // once per library
//
// The macros only build data: a descriptor per plugin and the one exported entry symbol.
// Creation never lets an exception escape; a failure reaches the host as a Status.
#pragma once

#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "demogen/config.h"
#include "demogen/config_struct.h"
#include "demogen/host_context.h"
#include "demogen/plugin_abi.h"
#include "demogen/status.h"
#include "demogen/version.h"

namespace demogen {
inline namespace v1 {
namespace internal {

// The descriptors of this library. Hidden visibility keeps one list per library.
__attribute__((visibility("hidden"))) inline std::vector<const DemogenPluginDescriptor*>&
LibraryDescriptors() {
  static std::vector<const DemogenPluginDescriptor*> list;
  return list;
}

inline void WriteStatus(DemogenStatusOut* out, StatusCode code, const std::string& message) {
  if (out == nullptr) return;
  out->code = static_cast<int32_t>(code);
  std::snprintf(out->message, sizeof out->message, "%s", message.c_str());
}

template <typename Impl, typename C, typename = void>
struct HasCreate : std::false_type {};
template <typename Impl, typename C>
struct HasCreate<Impl, C,
                 std::void_t<decltype(Impl::Create(std::declval<HostContext&>(), std::declval<C>()))>>
    : std::true_type {};

template <typename Impl, typename Iface, typename C>
struct PluginThunks {
  static_assert(std::is_base_of_v<Iface, Impl>,
                "DEMOGEN_PLUGIN: the plugin class must derive from the interface it names");
  static_assert(!std::is_abstract_v<Impl>,
                "DEMOGEN_PLUGIN: the plugin class is abstract; it must override every pure "
                "virtual method of its interface");
  static_assert(HasCreate<Impl, C>::value || std::is_constructible_v<Impl, HostContext&, C>,
                "DEMOGEN_PLUGIN: give the plugin class a constructor (HostContext&, Config) or a "
                "static Expected<std::unique_ptr<Impl>> Create(HostContext&, Config)");

  static void* Create(void* host, const void* config, DemogenStatusOut* status) noexcept {
    try {
      if (host == nullptr || config == nullptr) {
        WriteStatus(status, StatusCode::kInvalidArgument, "create called without host or config");
        return nullptr;
      }
      auto parsed = ReadConfig<C>(*static_cast<const Config*>(config));
      if (!parsed.ok()) {
        WriteStatus(status, parsed.status().code(), parsed.status().message());
        return nullptr;
      }
      auto& context = *static_cast<HostContext*>(host);
      if constexpr (HasCreate<Impl, C>::value) {
        auto made = Impl::Create(context, std::move(*parsed));
        if (!made.ok()) {
          WriteStatus(status, made.status().code(), made.status().message());
          return nullptr;
        }
        Iface* object = made->release();
        return static_cast<void*>(object);
      } else {
        Iface* object = new Impl(context, std::move(*parsed));
        return static_cast<void*>(object);
      }
    } catch (const std::exception& e) {
      WriteStatus(status, StatusCode::kInternal, std::string("create threw: ") + e.what());
    } catch (...) {
      WriteStatus(status, StatusCode::kInternal, "create threw a non-standard exception");
    }
    return nullptr;
  }

  static void Destroy(void* instance) noexcept {
    try {
      delete static_cast<Iface*>(instance);
    } catch (...) {  // a destructor must not throw; nothing sensible is left to do
    }
  }
};

template <typename Impl, typename Iface, typename C>
bool RegisterPlugin(const char* name, const char* version, const char* description, uint64_t flags) {
  static const std::string schema = SchemaOf<C>();
  static DemogenPluginDescriptor descriptor{};
  descriptor.struct_size = sizeof(DemogenPluginDescriptor);
  descriptor.abi_major = DEMOGEN_PLUGIN_ABI_MAJOR;
  descriptor.abi_minor = DEMOGEN_PLUGIN_ABI_MINOR;
  descriptor.kind = Iface::kKind.data();
  descriptor.kind_api_version = Iface::kApiVersion;
  descriptor.name = name;
  descriptor.version = version;
  descriptor.description = description;
  descriptor.config_schema = schema.c_str();
  descriptor.flags = flags;
  descriptor.create = &PluginThunks<Impl, Iface, C>::Create;
  descriptor.destroy = &PluginThunks<Impl, Iface, C>::Destroy;
  LibraryDescriptors().push_back(&descriptor);
  return true;
}

__attribute__((visibility("hidden"))) inline const DemogenPluginLibrary* LibraryEntry() {
  static const DemogenPluginLibrary library = [] {
    DemogenPluginLibrary lib{};
    lib.struct_size = sizeof(DemogenPluginLibrary);
    lib.abi_major = DEMOGEN_PLUGIN_ABI_MAJOR;
    lib.abi_minor = DEMOGEN_PLUGIN_ABI_MINOR;
    lib.sdk_version = DEMOGEN_SDK_VERSION;
    lib.toolchain = DEMOGEN_TOOLCHAIN_FINGERPRINT;
    lib.num_plugins = static_cast<uint32_t>(LibraryDescriptors().size());
    lib.plugins = LibraryDescriptors().data();
    return lib;
  }();
  return &library;
}

}  // namespace internal
}  // namespace v1
}  // namespace demogen

/// Declares one plugin of this library (see the file comment).
#define DEMOGEN_PLUGIN(Impl, Iface, ConfigStruct, name, version, description, flags)             \
  namespace {                                                                                  \
  [[maybe_unused]] const bool DEMOGEN_CONCAT_(demogen_plugin_registered_, __LINE__) =          \
      ::demogen::internal::RegisterPlugin<Impl, Iface, ConfigStruct>(name, version, description, \
                                                                    flags);                   \
  }                                                                                            \
  static_assert(true, "")

/// Emits the library's one exported symbol. Use exactly once per plugin library.
#define DEMOGEN_PLUGIN_LIBRARY()                                                         \
  extern "C" {                                                                           \
  __attribute__((visibility("default"), section(DEMOGEN_PLUGIN_SECTION), used)) const void* \
      demogen_plugin_entry_v1 = reinterpret_cast<const void*>(&::demogen::internal::LibraryEntry); \
  }                                                                                      \
  static_assert(true, "")
