# EnSight → Granary store and → OpenVDB converters arrive with issue 4; nothing is built here yet.
