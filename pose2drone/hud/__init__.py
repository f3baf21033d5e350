"""The operator's web HUD: live video with overlays, the state panels and the keys, guarded; and
the teaching session's page."""
