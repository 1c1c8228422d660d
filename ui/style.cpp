#include "ui/style.hpp"

#include "ui/key_bindings.hpp"

namespace aw::ui {

void ApplyStyle() {
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  io.Fonts->AddFontDefault();  // ProggyClean 13 px, compiled in: identical everywhere
  ImGui::StyleColorsDark();
  ImGuiStyle& s = ImGui::GetStyle();
  s.WindowRounding = 0;
  s.FrameRounding = 2;
  s.GrabRounding = 2;
  s.ScrollbarRounding = 2;
  s.TabRounding = 2;
  s.WindowBorderSize = 1;
  s.FramePadding = ImVec2(6, 3);
  s.ItemSpacing = ImVec2(8, 4);
  s.WindowPadding = ImVec2(8, 6);
  s.CellPadding = ImVec2(5, 2);
  ImVec4* c = s.Colors;
  c[ImGuiCol_WindowBg] = ImVec4(0.11f, 0.12f, 0.13f, 1.00f);
  c[ImGuiCol_ChildBg] = ImVec4(0.09f, 0.10f, 0.11f, 1.00f);
  c[ImGuiCol_PopupBg] = ImVec4(0.10f, 0.11f, 0.12f, 0.97f);
  c[ImGuiCol_Border] = ImVec4(0.25f, 0.27f, 0.29f, 1.00f);
  c[ImGuiCol_TitleBg] = ImVec4(0.14f, 0.15f, 0.17f, 1.00f);
  c[ImGuiCol_TitleBgActive] = ImVec4(0.16f, 0.18f, 0.21f, 1.00f);
  c[ImGuiCol_FrameBg] = ImVec4(0.18f, 0.19f, 0.21f, 1.00f);
  c[ImGuiCol_FrameBgHovered] = ImVec4(0.24f, 0.26f, 0.29f, 1.00f);
  c[ImGuiCol_FrameBgActive] = ImVec4(0.28f, 0.31f, 0.35f, 1.00f);
  c[ImGuiCol_Header] = ImVec4(0.20f, 0.24f, 0.29f, 1.00f);
  c[ImGuiCol_HeaderHovered] = ImVec4(0.26f, 0.32f, 0.40f, 1.00f);
  c[ImGuiCol_HeaderActive] = ImVec4(0.30f, 0.38f, 0.48f, 1.00f);
  c[ImGuiCol_Button] = ImVec4(0.20f, 0.23f, 0.27f, 1.00f);
  c[ImGuiCol_ButtonHovered] = ImVec4(0.28f, 0.34f, 0.42f, 1.00f);
  c[ImGuiCol_ButtonActive] = ImVec4(0.33f, 0.42f, 0.53f, 1.00f);
  c[ImGuiCol_SliderGrab] = ImVec4(0.40f, 0.62f, 0.90f, 1.00f);
  c[ImGuiCol_SliderGrabActive] = ImVec4(0.55f, 0.75f, 1.00f, 1.00f);
  c[ImGuiCol_CheckMark] = ImVec4(0.50f, 0.75f, 1.00f, 1.00f);
  c[ImGuiCol_Tab] = ImVec4(0.15f, 0.17f, 0.19f, 1.00f);
  c[ImGuiCol_TabHovered] = ImVec4(0.28f, 0.34f, 0.42f, 1.00f);
  c[ImGuiCol_TabActive] = ImVec4(0.22f, 0.28f, 0.35f, 1.00f);
  c[ImGuiCol_TableHeaderBg] = ImVec4(0.16f, 0.18f, 0.20f, 1.00f);
  c[ImGuiCol_TableRowBgAlt] = ImVec4(1.00f, 1.00f, 1.00f, 0.03f);
}

void MapKeysLikeGlfw(ImGuiIO* io) {
  io->KeyMap[ImGuiKey_Tab] = 258;
  io->KeyMap[ImGuiKey_LeftArrow] = static_cast<int>(Key::kLeft);
  io->KeyMap[ImGuiKey_RightArrow] = static_cast<int>(Key::kRight);
  io->KeyMap[ImGuiKey_UpArrow] = 265;
  io->KeyMap[ImGuiKey_DownArrow] = 264;
  io->KeyMap[ImGuiKey_PageUp] = 266;
  io->KeyMap[ImGuiKey_PageDown] = 267;
  io->KeyMap[ImGuiKey_Home] = static_cast<int>(Key::kHome);
  io->KeyMap[ImGuiKey_End] = static_cast<int>(Key::kEnd);
  io->KeyMap[ImGuiKey_Insert] = 260;
  io->KeyMap[ImGuiKey_Delete] = 261;
  io->KeyMap[ImGuiKey_Backspace] = 259;
  io->KeyMap[ImGuiKey_Space] = static_cast<int>(Key::kSpace);
  io->KeyMap[ImGuiKey_Enter] = 257;
  io->KeyMap[ImGuiKey_Escape] = static_cast<int>(Key::kEscape);
  io->KeyMap[ImGuiKey_KeyPadEnter] = 335;
  io->KeyMap[ImGuiKey_A] = 65;
  io->KeyMap[ImGuiKey_C] = 67;
  io->KeyMap[ImGuiKey_V] = 86;
  io->KeyMap[ImGuiKey_X] = 88;
  io->KeyMap[ImGuiKey_Y] = 89;
  io->KeyMap[ImGuiKey_Z] = 90;
}

}  // namespace aw::ui
