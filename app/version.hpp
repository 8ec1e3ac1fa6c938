#pragma once
// The version of this build: "0.1.0+g4102c92" (the commit it was built from,
// "-dirty" when the tree had changes), or "0.1.0" without git. app/CMakeLists.txt.

namespace ibvs::app {

const char* version();

}  // namespace ibvs::app
