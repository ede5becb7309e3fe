<?xml version="1.0" encoding="x-nope-42"?>
<robot name="r"/>
