#pragma once
// The commit the apps were built from (`git describe --always --dirty`, "-dirty" when the tree
// had uncommitted changes), written into every summary: a result names the build that made it.
namespace apps_build {
const char* commit();
}
