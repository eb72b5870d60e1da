<?xml version="1.0"?>
<!-- Malformed on purpose: the root element is not <robot> -->
<model name="bad"><link name="base"/></model>
