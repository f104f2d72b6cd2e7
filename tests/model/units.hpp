#pragma once
// Units the model tests write their sizes in. One definition for all of them: test_model is a
// unity build, whose files must not define the same name twice.

namespace rigtwin::model::test {

inline constexpr double um = 1e-6;

}  // namespace rigtwin::model::test
