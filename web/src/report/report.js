// report.html: placeholder, filled in below
import { readMeta, showError } from '../common/data.js';
try { readMeta(); } catch (e) { showError(e.message); }
