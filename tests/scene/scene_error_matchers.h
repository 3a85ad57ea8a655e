// The one check every bad-input test makes: calling f throws a SceneError at `where`
// ("file:line:col", or "" to skip the location) whose message contains `part`, and whose what()
// is the location followed by the message.
#pragma once

#include "scene/scene.h"

#include <gtest/gtest.h>

#include <string>

namespace kettle::test {

template <typename F>
::testing::AssertionResult throwsSceneErrorAt(F f, const std::string& where, const std::string& part) {
    try {
        f();
    } catch (const SceneError& e) {
        if (!where.empty() && e.loc().str() != where)
            return ::testing::AssertionFailure() << "at " << e.loc().str() << ", wanted " << where << ": " << e.what();
        if (e.message().find(part) == std::string::npos)
            return ::testing::AssertionFailure() << "message \"" << e.message() << "\" lacks \"" << part << "\"";
        if (std::string(e.what()) != e.loc().str() + ": " + e.message())
            return ::testing::AssertionFailure() << "what() is \"" << e.what() << "\"";
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "no SceneError";
}

}  // namespace kettle::test
