<?xml version="1.0" encoding="UTF-8"?>
<!-- Build description (FMI 2.0.4 adopts the FMI 3.0 format): how to compile
     sources/ into binaries/<platform>/EmbodimentController.so. -->
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="EmbodimentController" description="EmbodimentController as a shared library">
    <SourceFileSet language="C99">
      <SourceFile name="fmi2_glue.c"/>
      <SourceFile name="fmu_core.c"/>
      <SourceFile name="vsa_equations.c"/>
      <SourceFile name="model.c"/>
    </SourceFileSet>
    <Library name="m" description="C maths library (ceil, fabs, isfinite)"/>
  </BuildConfiguration>
</fmiBuildDescription>
