// Shared by the report painters: the Qt application that painting on images and PDFs needs.
#pragma once

namespace iw {

/// Creates the process's QGuiApplication once (fonts need one), on the offscreen platform
/// unless QT_QPA_PLATFORM names another; does nothing when an application already exists (the
/// wizard's).
void ensure_gui();

}  // namespace iw
