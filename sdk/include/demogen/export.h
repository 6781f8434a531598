// demogen/export.h: symbol visibility of the SDK library.
//
// Plugins are built with hidden visibility; the SDK's own classes are exported so that their
// type information and out-of-line destructors live once, in libdemogen_sdk.so.
#pragma once

#define DEMOGEN_API [[gnu::visibility("default")]]
