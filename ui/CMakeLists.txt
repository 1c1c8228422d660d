# ui/: ImGui views (issue 5/6); nothing built yet.
