/* demogen/plugin_abi.h: the C handshake between a plugin library and the host.
 *
 * A plugin library exports exactly one symbol, `demogen_plugin_entry_v1`, placed in the ELF
 * section "demogen" so the host can recognise plugin libraries without running them. The
 * symbol is a pointer to a function returning a DemogenPluginLibrary. The host checks every
 * field below before it trusts any C++ layout. The structs are append-only: new fields go at
 * the end with a minor ABI bump, and readers honour struct_size. */
#ifndef DEMOGEN_PLUGIN_ABI_H_
#define DEMOGEN_PLUGIN_ABI_H_

#include <stdint.h>

#define DEMOGEN_PLUGIN_ABI_MAJOR 1u
#define DEMOGEN_PLUGIN_ABI_MINOR 1u /* 1: the STATE_POLICY and LABELS_STATE flags */

/* The exported symbol's name and section. */
#define DEMOGEN_PLUGIN_ENTRY_SYMBOL "demogen_plugin_entry_v1"
#define DEMOGEN_PLUGIN_SECTION "demogen"

/* Descriptor flags. */
#define DEMOGEN_PLUGIN_FLAG_DETERMINISTIC 0x1u /* same config + seed => same outputs */
#define DEMOGEN_PLUGIN_FLAG_THREAD_SAFE 0x2u   /* one instance may be called concurrently */
#define DEMOGEN_PLUGIN_FLAG_NEEDS_GPU 0x4u     /* unusable without an accelerator */
#define DEMOGEN_PLUGIN_FLAG_ORACLE 0x8u        /* reads ground truth: ablations only */
/* A PolicyLearner that learns and acts from the observation vector (obs/state), not from frames:
 * demos it trains on must carry the whole vector the simulator reports (ABI 1.1). */
#define DEMOGEN_PLUGIN_FLAG_STATE_POLICY 0x10u
/* A DynamicsLabeler whose Label returns, for every frame, the whole observation vector the
 * simulator reports (what a STATE_POLICY needs), not only what a video shows (ABI 1.1). */
#define DEMOGEN_PLUGIN_FLAG_LABELS_STATE 0x20u
#define DEMOGEN_PLUGIN_KNOWN_FLAGS 0x3Fu

#ifdef __cplusplus
extern "C" {
#endif

/* Written by a failing create(); owned by the host. */
typedef struct DemogenStatusOut {
  int32_t code; /* demogen::StatusCode */
  char message[2048];
} DemogenStatusOut;

typedef struct DemogenPluginDescriptor {
  uint32_t struct_size; /* sizeof(DemogenPluginDescriptor) at the plugin's build */
  uint16_t abi_major;
  uint16_t abi_minor;
  const char* kind;          /* "simulator", "prompt_expander", ... */
  uint32_t kind_api_version; /* the interface's kApiVersion the plugin was built against */
  const char* name;          /* unique, [a-z0-9._-]+, e.g. "simulator-mujoco" */
  const char* version;       /* the plugin's own version, MAJOR.MINOR.PATCH */
  const char* description;   /* one line */
  const char* config_schema; /* TOML text, see demogen/config_struct.h; "" when none */
  uint64_t flags;            /* DEMOGEN_PLUGIN_FLAG_* */
  /* Returns the kind's interface pointer, or NULL with *status filled. Never throws.
   * host is a demogen::HostContext*, config a const demogen::Config* (validated). */
  void* (*create)(void* host, const void* config, DemogenStatusOut* status);
  /* Destroys an object create() returned. Never throws. */
  void (*destroy)(void* instance);
} DemogenPluginDescriptor;

typedef struct DemogenPluginLibrary {
  uint32_t struct_size; /* sizeof(DemogenPluginLibrary) at the plugin's build */
  uint16_t abi_major;
  uint16_t abi_minor;
  const char* sdk_version; /* "MAJOR.MINOR.PATCH" of the SDK the plugin was built against */
  const char* toolchain;   /* DEMOGEN_TOOLCHAIN_FINGERPRINT at the plugin's build */
  uint32_t num_plugins;
  const DemogenPluginDescriptor* const* plugins;
} DemogenPluginLibrary;

typedef const DemogenPluginLibrary* (*DemogenPluginEntryFn)(void);

#ifdef __cplusplus
}
#endif

/* The toolchain properties the SDK's C++ types depend on. Host and plugin must agree. */
#define DEMOGEN_STR_INNER_(x) #x
#define DEMOGEN_STR_(x) DEMOGEN_STR_INNER_(x)
#if defined(__clang__)
#define DEMOGEN_COMPILER_ "clang"
#elif defined(__GNUC__)
#define DEMOGEN_COMPILER_ "gcc"
#else
#define DEMOGEN_COMPILER_ "unknown"
#endif
#if defined(_LIBCPP_VERSION)
#define DEMOGEN_STDLIB_ "libc++"
#elif defined(__GLIBCXX__)
#define DEMOGEN_STDLIB_ "libstdc++;cxx11abi=" DEMOGEN_STR_(_GLIBCXX_USE_CXX11_ABI)
#else
#define DEMOGEN_STDLIB_ "unknown"
#endif
#define DEMOGEN_TOOLCHAIN_FINGERPRINT \
  DEMOGEN_COMPILER_ ";" DEMOGEN_STDLIB_ ";cxx=" DEMOGEN_STR_(__cplusplus) ";sdk-abi=" DEMOGEN_STR_(DEMOGEN_PLUGIN_ABI_MAJOR)

#endif /* DEMOGEN_PLUGIN_ABI_H_ */
