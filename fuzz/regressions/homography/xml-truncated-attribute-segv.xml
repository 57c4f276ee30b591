<?xml ?>
<opencv_storage>
<H1to2 id="oðAMLx">
<rows>3</rows>
  <cols>,3</cols>
  <dt>d</dt><data>
0.</data></H1to2>
<orage>
<H1to2 id=