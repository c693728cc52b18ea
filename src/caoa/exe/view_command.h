// `caoa view`: the interactive viewer pages of a `caoa align` result (pipeline/viewer_page.h).
#pragma once

namespace caoa {

int RunView(int argc, char** argv);

}  // namespace caoa
